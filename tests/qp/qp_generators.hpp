#pragma once
// Generators of hard convex QPs of the kinds in the Maros-Meszaros set, each with a known optimum
// built from chosen KKT data (x*, multipliers), for the DenseQp robustness tests and the
// bench/qp generator report (issue 21):
//
//   degenerate_lp      P = 0 (or rank 1-2), sparse integer-like A with equality rows, most
//                      variables at a bound at x*, many of them weakly active (zero multiplier),
//                      duplicated and combined rows, rows and columns scaled over decades;
//   low_rank           semidefinite P of rank << n, otherwise as above with fewer active bounds;
//   ill_conditioned    P positive semidefinite with eigenvalues spread over 1e10 (plus zeros);
//   nearly_indefinite  P = Q diag(lambda) Qᵀ with a chosen smallest eigenvalue lambda_min < 0
//                      (relative to lambda_max = 1): the solver must say non_convex and how much.
//   unbounded          a feasible problem plus a free ray d (P d = 0, A d = 0, d >= 0 allowed by
//                      the bounds) along which q·d < 0.
//   tiny_curvature     LP-like: P of rank n/4 .. n/2 whose non-zero eigenvalues spread over 1e12
//                      (most below 1e-8 of the largest), m ~ 2.5 n rows of which a third are
//                      bound rows (one non-zero), most variables at a bound, rows and columns
//                      scaled over three decades.
//   equal_cost_lp      P = 0, 85 % of the active constraints with zero multiplier: many vertices
//                      and edges of equal cost (dual degenerate), most variables at a bound.
//   badly_scaled       low-rank P, rows and columns scaled over six decades.
//   near_parallel      a third of the rows copies of earlier ones (or sums of two) perturbed by
//                      1e-7 relative: nearly parallel, not dependent.
//   equality_heavy     0.7 equality rows per variable (some duplicated), few inequalities.
//   free_bound_rows    LP-like; 60 % of the variables free, their bounds given as single-entry
//                      rows (scaled) instead.
//   mm_mixed           Maros-Meszaros-like mix: an LP with a few quadratic terms (P of rank 1-3),
//                      equality and inequality rows (0.35 and 0.9 per variable), 20 % exact copies
//                      and sums of earlier rows (consistent redundant equalities), 60 % of the
//                      active constraints with zero multiplier (dual degenerate), bound widths
//                      over six decades besides the infinite ones.
//
// The objective at x* is the optimum (KKT conditions are sufficient for convex QPs); it is
// evaluated in long double. Nothing here uses the solver.
#include "qp_test_utils.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <random>
#include <string>

namespace imacatch::qp::test {

enum class HardClass {
  degenerate_lp,
  low_rank,
  ill_conditioned,
  nearly_indefinite,
  unbounded,
  tiny_curvature,
  equal_cost_lp,
  badly_scaled,
  near_parallel,
  equality_heavy,
  free_bound_rows,
  mm_mixed
};

inline const char* to_string(HardClass c) {
  switch (c) {
    case HardClass::degenerate_lp: return "degenerate_lp";
    case HardClass::low_rank: return "low_rank";
    case HardClass::ill_conditioned: return "ill_conditioned";
    case HardClass::nearly_indefinite: return "nearly_indefinite";
    case HardClass::unbounded: return "unbounded";
    case HardClass::tiny_curvature: return "tiny_curvature";
    case HardClass::equal_cost_lp: return "equal_cost_lp";
    case HardClass::badly_scaled: return "badly_scaled";
    case HardClass::near_parallel: return "near_parallel";
    case HardClass::equality_heavy: return "equality_heavy";
    case HardClass::free_bound_rows: return "free_bound_rows";
    case HardClass::mm_mixed: return "mm_mixed";
  }
  return "?";
}

struct HardOptions {
  int n = 40;
  double eq_per_var = 0.25;     // equality rows per variable
  double ineq_per_var = 0.5;    // inequality rows per variable
  int rank = 0;                 // rank of P
  double cond = 1.0;            // ratio of the largest to the smallest non-zero eigenvalue of P
  double at_bound = 0.7;        // fraction of variables at a bound at x*
  double weak = 0.4;            // fraction of active constraints with zero multiplier
  double dup = 0.1;             // fraction of rows duplicated / combined from earlier rows
  int nnz_row = 4;              // non-zeros per general row
  double bound_rows = 0.0;      // fraction of rows with a single non-zero (bound rows)
  double decades = 2.0;         // row / column scales 10^U(-decades/2, decades/2)
  double lambda_min = 0.0;      // nearly_indefinite: smallest eigenvalue of P (lambda_max = 1)
  double near_parallel = 0.0;   // relative perturbation of the duplicated rows (0: exact copies)
  double free_vars = 0.0;       // fraction of variables whose bounds become single-entry rows
  double bound_decades = 0.0;   // bound widths scaled by 10^U(-bound_decades/2, bound_decades/2)
};

// Options of each class for size n (drawn with rng where the class has a range).
inline HardOptions hard_options(HardClass c, int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  HardOptions o;
  o.n = n;
  switch (c) {
    case HardClass::degenerate_lp:
      o.rank = U(rng) < 0.5 ? 0 : 1 + static_cast<int>(2 * U(rng));
      o.at_bound = 0.6 + 0.3 * U(rng);
      o.weak = 0.3 + 0.4 * U(rng);
      break;
    case HardClass::low_rank:
      o.rank = 1 + static_cast<int>(U(rng) * std::max(1, n / 10));
      o.at_bound = 0.3 + 0.3 * U(rng);
      break;
    case HardClass::ill_conditioned:
      o.rank = n / 2 + static_cast<int>(U(rng) * (n / 2));
      o.cond = 1e10;
      o.at_bound = 0.3 + 0.3 * U(rng);
      o.decades = 1.0;
      break;
    case HardClass::nearly_indefinite:
      o.rank = n;
      o.lambda_min = -std::pow(10.0, -3.0 - 2.0 * U(rng));  // -1e-3 .. -1e-5
      o.decades = 0.0;
      break;
    case HardClass::unbounded:
      o.rank = n / 4;
      o.at_bound = 0.4;
      break;
    case HardClass::tiny_curvature:
      o.rank = std::max(1, n / 4 + static_cast<int>(U(rng) * (n / 4)));
      o.cond = 1e12;
      o.at_bound = 0.6 + 0.3 * U(rng);
      o.weak = 0.3 + 0.4 * U(rng);
      o.ineq_per_var = 2.3;
      o.bound_rows = 0.3;
      o.decades = 1.0;
      break;
    case HardClass::equal_cost_lp:
      o.rank = 0;
      o.at_bound = 0.8;
      o.weak = 0.85;
      o.ineq_per_var = 1.0;
      break;
    case HardClass::badly_scaled:
      o.rank = 1 + static_cast<int>(U(rng) * std::max(1, n / 10));
      o.decades = 6.0;
      o.ineq_per_var = 1.0;
      break;
    case HardClass::near_parallel:
      o.rank = static_cast<int>(U(rng) * 3);
      o.dup = 0.35;
      o.near_parallel = 1e-7;
      o.ineq_per_var = 1.2;
      break;
    case HardClass::equality_heavy:
      o.rank = 1 + static_cast<int>(U(rng) * std::max(1, n / 4));
      o.eq_per_var = 0.7;
      o.ineq_per_var = 0.3;
      break;
    case HardClass::free_bound_rows:
      o.rank = static_cast<int>(U(rng) * 3);
      o.free_vars = 0.6;
      o.at_bound = 0.7;
      break;
    case HardClass::mm_mixed:
      o.rank = 1 + static_cast<int>(U(rng) * 3);
      o.eq_per_var = 0.35;
      o.ineq_per_var = 0.9;
      o.dup = 0.2;
      o.weak = 0.6;
      o.decades = 3.0;
      o.bound_decades = 6.0;
      break;
  }
  return o;
}

inline long double objective_ld(const Problem& p, const Eigen::VectorXd& x) {
  long double f = 0.0L;
  for (int i = 0; i < p.n(); ++i) {
    long double hx = 0.0L;
    for (int j = 0; j < p.n(); ++j) hx += static_cast<long double>(p.H(i, j)) * x(j);
    f += 0.5L * x(i) * hx + static_cast<long double>(p.g(i)) * x(i);
  }
  return f;
}

// Random orthogonal n x n matrix (QR of a Gaussian matrix).
inline Eigen::MatrixXd random_orthogonal(int n, std::mt19937& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::MatrixXd G(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) G(i, j) = N(rng);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(G);
  return qr.householderQ() * Eigen::MatrixXd::Identity(n, n);
}

// P = D Mᵀ diag(lambda) M D with M rank x n (Gaussian, sparse-ish) and lambda log-spaced over
// [1/cond, 1]; for lambda_min < 0, P = Q diag(lambda_min, ..., 1) Qᵀ exactly (no D).
inline Eigen::MatrixXd hard_hessian(const HardOptions& o, const Eigen::VectorXd& col_scale,
                                    std::mt19937& rng) {
  const int n = o.n;
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  if (o.lambda_min < 0.0) {
    Eigen::VectorXd lam(n);
    for (int i = 0; i < n; ++i) lam(i) = std::pow(10.0, -2.0 * U(rng));  // in [0.01, 1]
    lam(0) = o.lambda_min;
    lam(n - 1) = 1.0;
    const Eigen::MatrixXd Q = random_orthogonal(n, rng);
    Eigen::MatrixXd P = Q * lam.asDiagonal() * Q.transpose();
    return 0.5 * (P + P.transpose());
  }
  if (o.rank == 0) return Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(o.rank, n);
  for (int i = 0; i < o.rank; ++i) {
    for (int j = 0; j < n; ++j) {
      if (U(rng) < 0.3 || j % o.rank == i) M(i, j) = N(rng);
    }
    const double lam = std::pow(o.cond, -static_cast<double>(i) / std::max(1, o.rank - 1));
    M.row(i) *= std::sqrt(lam) / std::max(1e-300, M.row(i).norm());
  }
  Eigen::MatrixXd P = col_scale.asDiagonal() * (M.transpose() * M) * col_scale.asDiagonal();
  return 0.5 * (P + P.transpose());
}

// free_bound_rows: a fraction of the variables loses its bounds, which become a row c e_jᵀ x in
// [c lb_j, c ub_j] (c scaled, either sign) carrying the bound's multiplier y_b / c: g and the
// optimum are unchanged.
inline void move_bounds_to_rows(std::mt19937& rng, double fraction, Problem& p, Eigen::VectorXd& y_b,
                                Eigen::VectorXd& y_r) {
  if (!(fraction > 0.0)) return;  // draws nothing: the other classes keep their random streams
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const int n = p.n();
  for (int j = 0; j < n; ++j) {
    if (!(U(rng) < fraction)) continue;
    const int i = p.m();
    const double c = (U(rng) < 0.5 ? -1.0 : 1.0) * std::pow(10.0, U(rng) - 0.5);
    p.A.conservativeResize(i + 1, Eigen::NoChange);
    p.bl.conservativeResize(i + 1);
    p.bu.conservativeResize(i + 1);
    y_r.conservativeResize(i + 1);
    p.A.row(i).setZero();
    p.A(i, j) = c;
    const double lo = c > 0.0 ? c * p.lb(j) : c * p.ub(j);
    const double hi = c > 0.0 ? c * p.ub(j) : c * p.lb(j);
    p.bl(i) = std::isfinite(lo) ? lo : -kInf;
    p.bu(i) = std::isfinite(hi) ? hi : kInf;
    y_r(i) = y_b(j) / c;
    y_b(j) = 0.0;
    p.lb(j) = -kInf;
    p.ub(j) = kInf;
  }
}

// A Maros-Meszaros-like problem with a known optimum x* (see the header comment).
inline Problem hard_problem(std::mt19937& rng, const HardOptions& o) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const int n = o.n;
  const int m_eq = static_cast<int>(o.eq_per_var * n);
  const int m = m_eq + static_cast<int>(o.ineq_per_var * n);
  auto scale = [&] { return std::pow(10.0, o.decades * (U(rng) - 0.5)); };
  Eigen::VectorXd cs(n);
  for (int j = 0; j < n; ++j) cs(j) = scale();
  auto weak = [&] { return U(rng) < o.weak; };
  auto multiplier = [&] { return weak() ? 0.0 : 0.1 + U(rng); };

  Problem p;
  p.H = hard_hessian(o, cs, rng);
  // x* and the bounds: at_bound of the variables sit on lb (mostly 0) or ub.
  p.x_star.resize(n);
  p.lb.resize(n);
  p.ub.resize(n);
  Eigen::VectorXd y_b = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n; ++j) {
    double width = (1.0 + 4.0 * U(rng)) / cs(j);
    if (o.bound_decades > 0.0) width *= std::pow(10.0, o.bound_decades * (U(rng) - 0.5));
    if (U(rng) < o.at_bound) {
      if (U(rng) < 0.7) {
        p.lb(j) = 0.0;
        p.ub(j) = U(rng) < 0.5 ? kInf : width;
        p.x_star(j) = 0.0;
        y_b(j) = -multiplier();
      } else {
        p.ub(j) = width;
        p.lb(j) = U(rng) < 0.3 ? -kInf : 0.0;
        p.x_star(j) = width;
        y_b(j) = multiplier();
      }
    } else {
      const double kind = U(rng);
      p.x_star(j) = (0.1 + U(rng)) / cs(j);
      p.lb(j) = kind < 0.2 ? -kInf : 0.0;
      p.ub(j) = kind < 0.2 || kind > 0.6 ? kInf : p.x_star(j) + width;
    }
  }
  // Rows: sparse integer-like coefficients, scaled; equality, active and inactive inequalities,
  // and duplicated / combined rows (dependent, consistent).
  p.A = Eigen::MatrixXd::Zero(m, n);
  p.bl.resize(m);
  p.bu.resize(m);
  Eigen::VectorXd y_r = Eigen::VectorXd::Zero(m);
  const double coefs[] = {1.0, -1.0, 2.0, -2.0, 0.5, 3.0};
  for (int i = 0; i < m; ++i) {
    const bool eq = i < m_eq;
    if (i >= 2 && U(rng) < o.dup) {
      const int a = static_cast<int>(U(rng) * i);
      const int b = static_cast<int>(U(rng) * i);
      const double alpha = U(rng) < 0.5 ? 1.0 : 2.0;
      p.A.row(i) = alpha * p.A.row(a);
      if (a != b && U(rng) < 0.5) p.A.row(i) += p.A.row(b);
      if (o.near_parallel > 0.0) {  // every entry of the row's support moves by a relative 1e-7
        for (int j = 0; j < n; ++j) p.A(i, j) *= 1.0 + o.near_parallel * N(rng);
      }
    } else {
      const int nnz = o.bound_rows > 0.0 && U(rng) < o.bound_rows ? 1 : o.nnz_row;
      for (int k = 0; k < nnz; ++k) {
        const int j = static_cast<int>(U(rng) * n);
        p.A(i, j) += (U(rng) < 0.7 ? coefs[static_cast<int>(U(rng) * 6)] : N(rng)) * cs(j);
      }
      p.A.row(i) *= scale();
    }
    const double ax = p.A.row(i).dot(p.x_star);
    const double slack = (0.1 + U(rng)) * std::max(1e-3, p.A.row(i).lpNorm<Eigen::Infinity>());
    if (eq) {
      p.bl(i) = p.bu(i) = ax;
      y_r(i) = weak() ? 0.0 : N(rng);
    } else if (U(rng) < 0.5) {  // active: one side at ax, the other open or at a slack
      const bool upper = U(rng) < 0.5;
      const double other = U(rng) < 0.5 ? kInf : slack;
      p.bl(i) = upper ? ax - other : ax;
      p.bu(i) = upper ? ax : ax + other;
      y_r(i) = upper ? multiplier() : -multiplier();
    } else {
      p.bl(i) = U(rng) < 0.4 ? -kInf : ax - slack;
      p.bu(i) = U(rng) < 0.4 ? kInf : ax + slack;
    }
  }
  move_bounds_to_rows(rng, o.free_vars, p, y_b, y_r);
  p.g = -p.H * p.x_star - y_b - p.A.transpose() * y_r;
  p.f_star = static_cast<double>(objective_ld(p, p.x_star));
  p.y_b_star = y_b;
  p.y_r_star = y_r;
  return p;
}

// A problem of class c (unbounded: a feasible problem with a free descent ray added).
inline Problem hard_problem(std::mt19937& rng, HardClass c, int n) {
  HardOptions o = hard_options(c, n, rng);
  if (c != HardClass::unbounded) return hard_problem(rng, o);
  // The ray: one variable j with P's row/column j zero, no upper bound, lb = 0, and every row
  // containing x_j open in the direction of A(:, j); then q_j < 0 makes x_j -> inf improve.
  Problem p = hard_problem(rng, o);
  const int j = static_cast<int>(std::uniform_real_distribution<double>(0.0, 1.0)(rng) * n);
  p.H.row(j).setZero();
  p.H.col(j).setZero();
  p.lb(j) = 0.0;
  p.ub(j) = kInf;
  for (int i = 0; i < p.m(); ++i) {
    if (p.A(i, j) > 0.0) p.bu(i) = kInf;
    if (p.A(i, j) < 0.0) p.bl(i) = -kInf;
  }
  p.g(j) = -1.0;
  p.f_star = -kInf;
  return p;
}

}  // namespace imacatch::qp::test
