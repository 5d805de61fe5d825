// Conversions between DenseQp data and the OSQP form; see osqp_form.hpp.
#include "imacatch/qp/osqp_form.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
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

OsqpSolveReport solve_osqp(const OsqpProblem& p, int reps, const DenseQpSettings& s) {
  OsqpSolveReport rep;
  DenseQp qp;
  qp.settings() = s;
  load_osqp(p, qp);
  reps = std::max(reps, 1);
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(reps));
  for (int r = 0; r < reps; ++r) {
    qp.H();  // stale factorisation: every repetition is a full cold solve
    qp.reset_warm_start();
    rep.status = qp.solve();
    us.push_back(qp.info().solve_time_s * 1e6);
  }
  std::sort(us.begin(), us.end());
  rep.solve_us = us[us.size() / 2];
  rep.x = qp.x();
  rep.objective = qp.info().objective;
  rep.iterations = qp.info().iterations;
  return rep;
}

}  // namespace imacatch::qp
