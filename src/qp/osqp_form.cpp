// Conversions between DenseQp data and the OSQP form; see osqp_form.hpp.
#include "imacatch/qp/osqp_form.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

namespace imacatch::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool bounded(double v) { return std::isfinite(v) && std::abs(v) < kInfinity; }

OsqpProblem fold(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::VectorXd& lb,
                 const Eigen::VectorXd& ub, const Eigen::MatrixXd& A, const Eigen::VectorXd& bl,
                 const Eigen::VectorXd& bu) {
  const auto n = H.rows();
  std::vector<Eigen::Index> bound_rows;
  for (Eigen::Index j = 0; j < n; ++j) {
    if (bounded(lb(j)) || bounded(ub(j))) bound_rows.push_back(j);
  }
  const auto m = A.rows() + static_cast<Eigen::Index>(bound_rows.size());
  OsqpProblem p;
  p.P = H;
  p.q = g;
  p.A.setZero(m, n);
  p.l.resize(m);
  p.u.resize(m);
  p.A.topRows(A.rows()) = A;
  p.l.head(A.rows()) = bl;
  p.u.head(A.rows()) = bu;
  for (std::size_t i = 0; i < bound_rows.size(); ++i) {
    const auto r = A.rows() + static_cast<Eigen::Index>(i);
    p.A(r, bound_rows[i]) = 1.0;
    p.l(r) = lb(bound_rows[i]);
    p.u(r) = ub(bound_rows[i]);
  }
  return p;
}

}  // namespace

OsqpProblem to_osqp(const DenseProblem& d) { return fold(d.H, d.g, d.lb, d.ub, d.A, d.bl, d.bu); }

OsqpProblem to_osqp(const DenseQp& qp) {
  return fold(qp.H(), qp.g(), qp.lb(), qp.ub(), qp.A(), qp.bl(), qp.bu());
}

void load_osqp(const OsqpProblem& p, DenseQp& qp) {
  const int n = p.n();
  const int m = p.m();
  // Classify rows: a single non-zero entry c at column j is the bound l/c <= x_j <= u/c.
  Eigen::VectorXd lb = Eigen::VectorXd::Constant(n, -kInf);
  Eigen::VectorXd ub = Eigen::VectorXd::Constant(n, kInf);
  std::vector<int> general;
  for (int i = 0; i < m; ++i) {
    int nnz = 0;
    int col = -1;
    for (int j = 0; j < n; ++j) {
      if (p.A(i, j) != 0.0) {
        ++nnz;
        col = j;
      }
    }
    if (nnz != 1) {
      general.push_back(i);
      continue;
    }
    const double c = p.A(i, col);
    const double lo_row = c > 0 ? p.l(i) : p.u(i);  // dividing by c < 0 swaps the sides
    const double hi_row = c > 0 ? p.u(i) : p.l(i);
    const double lo = bounded(lo_row) ? lo_row / c : -kInf;
    const double hi = bounded(hi_row) ? hi_row / c : kInf;
    const double new_lo = std::max(lb(col), lo);
    const double new_hi = std::min(ub(col), hi);
    if (new_lo > new_hi) {  // contradicting bounds: keep the row, the solver reports infeasible
      general.push_back(i);
      continue;
    }
    lb(col) = new_lo;
    ub(col) = new_hi;
  }
  qp.resize(n, static_cast<int>(general.size()));
  qp.H() = p.P.triangularView<Eigen::Upper>();
  qp.H().triangularView<Eigen::StrictlyLower>() = p.P.transpose().triangularView<Eigen::StrictlyLower>();
  qp.g() = p.q;
  qp.lb() = lb;
  qp.ub() = ub;
  for (std::size_t r = 0; r < general.size(); ++r) {
    const int i = general[r];
    qp.A().row(static_cast<Eigen::Index>(r)) = p.A.row(i);
    qp.bl()(static_cast<Eigen::Index>(r)) = p.l(i);
    qp.bu()(static_cast<Eigen::Index>(r)) = p.u(i);
  }
}

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Smallest eigenvalue of the symmetric H over the largest |eigenvalue| (0 for H = 0).
double min_eigenvalue_ratio(const Eigen::MatrixXd& H) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H, Eigen::EigenvaluesOnly);
  const Eigen::VectorXd& ev = es.eigenvalues();
  const double top = ev.cwiseAbs().maxCoeff();
  return top > 0.0 ? ev.minCoeff() / top : 0.0;
}

std::string status_detail(Status s, const Info& info, double eig_ratio, const DenseQpSettings& st) {
  char buf[400];
  switch (s) {
    case Status::non_convex:
      std::snprintf(buf, sizeof buf,
                    "P is indefinite: smallest eigenvalue %.3g relative to the largest (accepted "
                    "down to -%.1g); add at least that much times the largest eigenvalue to the "
                    "diagonal to regularise",
                    eig_ratio, st.eps_reg);
      return buf;
    case Status::unbounded:
      std::snprintf(buf, sizeof buf,
                    "certified ray d with P d = 0, A d in the recession cone of the constraints "
                    "and q.d < 0 (tolerance %.0e): the objective has no lower bound",
                    st.cert_tol);
      return buf;
    case Status::infeasible:
      std::snprintf(buf, sizeof buf,
                    "the constraints admit no point (certified by dependent inconsistent "
                    "equalities or a Farkas certificate, tolerance %.0e)",
                    st.cert_tol);
      return buf;
    case Status::ill_conditioned:
      std::snprintf(buf, sizeof buf,
                    "x is not resolved: KKT residuals primal %.2g, dual %.2g, multiplier sign "
                    "%.2g (tolerance %.0e), duality gap %.2g (tolerance %.0e), after %d "
                    "active-set changes and %d proximal rounds (weight %.0e); P is too "
                    "ill-conditioned for the requested accuracy",
                    info.primal_residual, info.dual_residual, info.dual_sign_residual,
                    st.verify_tol, info.duality_gap, st.gap_tol, info.iterations,
                    info.refinements, info.prox_weight);
      return buf;
    case Status::iteration_limit:
      std::snprintf(buf, sizeof buf, "stopped after %d active-set changes and %d proximal rounds",
                    info.iterations, info.refinements);
      return buf;
    case Status::invalid_input: return "invalid QP data (NaN, l > u or sizes)";
    case Status::optimal:
    case Status::not_solved: break;
  }
  return "";
}

}  // namespace

OsqpSolveReport solve_osqp(const OsqpProblem& p, int reps, const DenseQpSettings& s, bool warm) {
  OsqpSolveReport rep;
  DenseQp qp;
  qp.settings() = s;
  qp.settings().verify_always = true;  // report the KKT residuals of every answer
  load_osqp(p, qp);
  reps = std::max(reps, 1);
  for (int r = 0; r < reps; ++r) {
    qp.H();  // stale factorisation and row norms: every repetition is a full cold solve
    qp.A();
    qp.reset_warm_start();
    const Status st = qp.solve();
    rep.solve_us.push_back(qp.info().solve_time_s * 1e6);
    if (r == 0) {
      rep.status = st;
      rep.x = qp.x();
      rep.info = qp.info();
    }
  }
  rep.median_us = median(rep.solve_us);
  rep.objective = rep.info.objective;
  if (warm) {
    std::vector<double> us;
    for (int r = 0; r < reps; ++r) {
      qp.solve();  // same data: factorisation, row norms and working set reused
      us.push_back(qp.info().solve_time_s * 1e6);
    }
    rep.warm_us = median(us);
  }
  if (rep.status == Status::non_convex) rep.min_eig_ratio = min_eigenvalue_ratio(qp.H());
  rep.detail = status_detail(rep.status, rep.info, rep.min_eig_ratio, s);
  return rep;
}

}  // namespace imacatch::qp
