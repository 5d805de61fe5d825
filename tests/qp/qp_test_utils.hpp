#pragma once
// Random QPs with a known optimum (built from chosen KKT data) and a KKT checker for the qp tests.
#include "imacatch/qp/dense_qp.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace imacatch::qp::test {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

struct Problem {
  Eigen::MatrixXd H, A;
  Eigen::VectorXd g, lb, ub, bl, bu;
  Eigen::VectorXd x_star;  // an optimal point
  Eigen::VectorXd y_b_star, y_r_star;  // its multipliers (OSQP convention), where the generator keeps them
  double f_star = 0.0;
  int n() const { return static_cast<int>(H.rows()); }
  int m() const { return static_cast<int>(A.rows()); }
};

struct GenOptions {
  int n = 10;
  int m = 10;
  int rank = -1;            // rank of H (-1: full, positive definite)
  double p_eq = 0.2;        // row kinds
  double p_active = 0.4;
  double p_weak = 0.2;      // active rows with zero multiplier (weakly active)
  double p_dup = 0.1;       // rows duplicated / combined from earlier rows
  double p_bound_active = 0.2;
  double p_bound_inf = 0.3;
};

inline double objective(const Problem& p, const Eigen::VectorXd& x) {
  return 0.5 * x.dot(p.H * x) + p.g.dot(x);
}

// Builds a problem whose KKT conditions hold at x_star by construction.
inline Problem random_problem(std::mt19937& rng, const GenOptions& o) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const int n = o.n;
  const int m = o.m;
  Problem p;
  const int r = o.rank < 0 ? n : o.rank;
  Eigen::MatrixXd M(std::max(r, 1), n);
  for (int i = 0; i < M.rows(); ++i)
    for (int j = 0; j < n; ++j) M(i, j) = N(rng);
  p.H = r == 0 ? Eigen::MatrixXd::Zero(n, n) : Eigen::MatrixXd(M.transpose() * M / n);
  if (o.rank < 0) p.H.diagonal().array() += 0.1;
  p.x_star.resize(n);
  for (int j = 0; j < n; ++j) p.x_star(j) = N(rng);
  p.A.resize(m, n);
  p.bl.resize(m);
  p.bu.resize(m);
  Eigen::VectorXd y_rows = Eigen::VectorXd::Zero(m);
  for (int i = 0; i < m; ++i) {
    if (i >= 2 && U(rng) < o.p_dup) {  // duplicate or combine earlier rows, consistent bounds
      const int a = static_cast<int>(U(rng) * i);
      const int b = static_cast<int>(U(rng) * i);
      if (U(rng) < 0.5) {
        p.A.row(i) = p.A.row(a);
        p.bl(i) = p.bl(a);
        p.bu(i) = p.bu(a);
        y_rows(i) = 0.0;
        continue;
      }
      p.A.row(i) = p.A.row(a) + 0.5 * p.A.row(b);
    } else {
      for (int j = 0; j < n; ++j) p.A(i, j) = N(rng);
    }
    const double ax = p.A.row(i).dot(p.x_star);
    const double kind = U(rng);
    if (kind < o.p_eq) {
      p.bl(i) = p.bu(i) = ax;
      y_rows(i) = N(rng);
    } else if (kind < o.p_eq + o.p_active) {
      const bool upper = U(rng) < 0.5;
      const double other = U(rng) < 0.3 ? kInf : 0.1 + U(rng);
      const double y = U(rng) < o.p_weak ? 0.0 : 0.1 + U(rng);
      if (upper) {
        p.bu(i) = ax;
        p.bl(i) = ax - other;
        y_rows(i) = y;
      } else {
        p.bl(i) = ax;
        p.bu(i) = ax + other;
        y_rows(i) = -y;
      }
    } else {
      p.bl(i) = U(rng) < 0.3 ? -kInf : ax - 0.05 - U(rng);
      p.bu(i) = U(rng) < 0.3 ? kInf : ax + 0.05 + U(rng);
    }
  }
  p.lb.resize(n);
  p.ub.resize(n);
  Eigen::VectorXd y_b = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n; ++j) {
    const double x = p.x_star(j);
    const double kind = U(rng);
    if (kind < o.p_bound_active) {
      const double y = U(rng) < o.p_weak ? 0.0 : 0.1 + U(rng);
      if (U(rng) < 0.5) {
        p.lb(j) = x;
        p.ub(j) = x + 0.1 + U(rng);
        y_b(j) = -y;
      } else {
        p.ub(j) = x;
        p.lb(j) = x - 0.1 - U(rng);
        y_b(j) = y;
      }
    } else if (kind < o.p_bound_active + o.p_bound_inf) {
      p.lb(j) = -kInf;
      p.ub(j) = kInf;
    } else {
      p.lb(j) = x - 0.1 - 2 * U(rng);
      p.ub(j) = x + 0.1 + 2 * U(rng);
    }
  }
  p.g = -p.H * p.x_star - y_b - p.A.transpose() * y_rows;
  p.f_star = objective(p, p.x_star);
  return p;
}

struct KktError {
  double stationarity = 0, primal = 0, dual = 0, complementarity = 0;
  double max() const { return std::max({stationarity, primal, dual, complementarity}); }
};

// KKT residuals with OSQP's sign convention (H x + g + y_b + Aᵀ y_r = 0; y > 0 at upper sides).
inline KktError kkt_error(const Problem& p, const Eigen::VectorXd& x, const Eigen::VectorXd& yb,
                          const Eigen::VectorXd& yr) {
  KktError e;
  const double scale = std::max(1.0, p.g.lpNorm<Eigen::Infinity>());
  e.stationarity = (p.H * x + p.g + yb + p.A.transpose() * yr).lpNorm<Eigen::Infinity>() / scale;
  auto side = [&](double v, double lo, double up, double y) {
    const double lo_viol = std::isfinite(lo) ? std::max(0.0, lo - v) : 0.0;
    const double up_viol = std::isfinite(up) ? std::max(0.0, v - up) : 0.0;
    e.primal = std::max({e.primal, lo_viol, up_viol});
    const double yp = std::max(0.0, y);   // upper multiplier
    const double ym = std::max(0.0, -y);  // lower multiplier
    if (!std::isfinite(up)) e.dual = std::max(e.dual, yp);
    if (!std::isfinite(lo)) e.dual = std::max(e.dual, ym);
    if (std::isfinite(up)) e.complementarity = std::max(e.complementarity, yp * std::abs(up - v));
    if (std::isfinite(lo)) e.complementarity = std::max(e.complementarity, ym * std::abs(v - lo));
  };
  for (int j = 0; j < p.n(); ++j) side(x(j), p.lb(j), p.ub(j), yb(j));
  const Eigen::VectorXd ax = p.A * x;
  for (int i = 0; i < p.m(); ++i) side(ax(i), p.bl(i), p.bu(i), yr(i));
  return e;
}

// Independent oracle: enumerate every choice (inactive / lower / upper) of the bounds and rows,
// solve each equality-constrained KKT system with a rank-revealing solver, keep the best feasible.
struct OracleResult {
  bool feasible = false;
  Eigen::VectorXd x;
  double f = 0.0;
};

inline OracleResult enumeration_oracle(const Problem& p) {
  const int n = p.n();
  const int m = p.m();
  const int K = n + m;
  Eigen::MatrixXd C(K, n);
  Eigen::VectorXd lo(K), up(K);
  C.topRows(n).setIdentity();
  C.bottomRows(m) = p.A;
  lo << p.lb, p.bl;
  up << p.ub, p.bu;
  OracleResult best;
  long total = 1;
  for (int k = 0; k < K; ++k) total *= 3;
  for (long code = 0; code < total; ++code) {
    long c = code;
    std::vector<int> rows;
    std::vector<double> rhs;
    bool skip = false;
    for (int k = 0; k < K; ++k) {
      const int choice = static_cast<int>(c % 3);
      c /= 3;
      if (choice == 1) {
        if (!std::isfinite(lo(k))) skip = true;
        rows.push_back(k);
        rhs.push_back(lo(k));
      } else if (choice == 2) {
        if (!std::isfinite(up(k)) || lo(k) == up(k)) skip = true;
        rows.push_back(k);
        rhs.push_back(up(k));
      }
    }
    if (skip || static_cast<int>(rows.size()) > n) continue;
    const int q = static_cast<int>(rows.size());
    Eigen::MatrixXd KKT = Eigen::MatrixXd::Zero(n + q, n + q);
    Eigen::VectorXd b(n + q);
    KKT.topLeftCorner(n, n) = p.H;
    b.head(n) = -p.g;
    for (int j = 0; j < q; ++j) {
      KKT.block(0, n + j, n, 1) = C.row(rows[j]).transpose();
      KKT.block(n + j, 0, 1, n) = C.row(rows[j]);
      b(n + j) = rhs[j];
    }
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(KKT);
    const Eigen::VectorXd sol = cod.solve(b);
    if ((KKT * sol - b).norm() > 1e-9 * (1.0 + b.norm())) continue;
    const Eigen::VectorXd x = sol.head(n);
    const Eigen::VectorXd cx = C * x;
    bool ok = true;
    for (int k = 0; k < K && ok; ++k) {
      if (cx(k) < lo(k) - 1e-9 || cx(k) > up(k) + 1e-9) ok = false;
    }
    if (!ok) continue;
    const double f = objective(p, x);
    if (!best.feasible || f < best.f) {
      best.feasible = true;
      best.f = f;
      best.x = x;
    }
  }
  return best;
}

inline void load(DenseQp& qp, const Problem& p) {
  if (qp.n() != p.n() || qp.m() != p.m()) qp.resize(p.n(), p.m());
  qp.H() = p.H;
  qp.g() = p.g;
  qp.lb() = p.lb;
  qp.ub() = p.ub;
  qp.A() = p.A;
  qp.bl() = p.bl;
  qp.bu() = p.bu;
}

}  // namespace imacatch::qp::test
