#pragma once
// Certificates of the convex QP verdicts, evaluated on the problem data as given (issue 21):
//
//   minimise 1/2 x'Hx + g'x   s.t.  lb <= x <= ub,   bl <= A x <= bu
//
// with multipliers in OSQP's sign convention (H x + g + y_b + Aᵀ y_r = 0; y > 0 on an active
// upper side, y < 0 on an active lower side). Values with |v| >= kInfinity are no bound.
//
// Optimality (kkt_residuals, kkt_certified): x, y are optimal to the tolerances when all four hold
//   primal       max over bounds / row sides of the violation per unit row norm, relative to
//                max(1, |b| / |a|)                                         <= tol.primal
//   dual         |H x + g + y_b + Aᵀ y_r|_inf relative to max(1, |H x|, |g|, |y_b|, |Aᵀ y_r|)
//                                                                          <= tol.dual
//   dual_sign    the largest multiplier on a side that has no bound (y_k > 0 with ub_k infinite,
//                y_k < 0 with lb_k infinite), in gradient units |y_k| |a_k|, relative to the same
//                scale as dual (such a y makes the dual objective -inf)      <= tol.dual
//   gap          the duality gap |f(x) - d(y)| / max(1, |f|, |d|) with f = 1/2 x'Hx + g'x and
//                the dual objective d = -1/2 x'Hx - sigma(y), sigma(y) = sum_k max(y_k, 0) ub_k
//                + min(y_k, 0) lb_k over the sides with a bound (the support function of the
//                constraint set); for feasible x and stationary y it is x'(Hx + g + Nᵀ y) plus
//                the complementarity products |y_k| * slack_k       <= tol.gap
//                The reported gap adds sigma's round-off bound u sum_k |y_k b_k| (u = 2^-53:
//                each product is a double) and sum_k |y_k| violation_k (an x outside a side may
//                lie that far below f*), so multipliers of 1e8 on rows violated by 1e-9 cannot
//                pass as a 1e-8 gap. It also adds sum_j |r_d,j| D_j, r_d = H x + g + y_b + Aᵀ y_r:
//                weak duality holds only for stationary y; with a residual r_d,
//                f* >= d(y) + r_dᵀ (x* - x), and |x*_j - x_j| <= D_j, the distance to the
//                farther bound for a variable with a finite box (exact), else max(1, |x_j|)
//                (assumed: x* within the size of x). (Found
//                with the interior-point recovery: on an LP with rows parallel to 1e-7, a point
//                with relative stationarity 1.2e-9 and |x - x*| = 6.6 passed a 9.7e-9 gap with
//                an objective 2.0e-8 off.)
// A stationary point with a multiplier of the wrong sign or on an inactive side fails dual_sign
// or gap; by weak duality f(x) - f* <= f(x) - d(y) for feasible x and stationary y, and the
// added terms cover the round-off, the violation and the stationarity residual, so gap bounds
// the objective error.
//
// Infeasibility (farkas_residuals, farkas_certified): y (y_b, y_r) certifies that no x satisfies
// the constraints when w = y_b + Aᵀ y_r = 0 and sigma(y) < 0 (for any feasible x,
// 0 = wᵀx <= sigma(y)). Accepted with tolerance: y has no component on a side without bound,
// support = sigma(y) < 0 and |w|_1 max(1, x_scale) <= cert_tol * (-support) (a feasible point
// would lie 1/cert_tol times farther out than x_scale).
//
// Neither allocates (scratch: at least 2 n + m entries, caller-owned; row_norms |a_i|, computed
// when not given); cost O(n^2 + n m).
#include "imacatch/qp/dense_qp.hpp"

#include <Eigen/Core>

namespace imacatch::qp {

struct KktResiduals {
  double primal = 0.0;
  double dual = 0.0;
  double dual_sign = 0.0;
  double gap = 0.0;
  double objective = 0.0;  // f(x)
};

struct KktTolerances {
  double primal = 1e-6;
  double dual = 1e-6;
  double gap = 1e-8;
};

KktResiduals kkt_residuals(const QpView& p, const Eigen::Ref<const Eigen::VectorXd>& x,
                           const Eigen::Ref<const Eigen::VectorXd>& y_bounds,
                           const Eigen::Ref<const Eigen::VectorXd>& y_rows,
                           Eigen::Ref<Eigen::VectorXd> scratch,
                           const Eigen::Ref<const Eigen::VectorXd>& row_norms =
                               Eigen::VectorXd()) noexcept;

bool kkt_certified(const KktResiduals& r, const KktTolerances& tol) noexcept;

struct FarkasResiduals {
  double w1 = 0.0;       // |y_b + Aᵀ y_r|_1
  double support = 0.0;  // sigma(y); +inf if y has a component on a side without bound
};

FarkasResiduals farkas_residuals(const QpView& p, const Eigen::Ref<const Eigen::VectorXd>& y_bounds,
                                 const Eigen::Ref<const Eigen::VectorXd>& y_rows,
                                 Eigen::Ref<Eigen::VectorXd> scratch) noexcept;

bool farkas_certified(const FarkasResiduals& r, double x_scale, double cert_tol) noexcept;

}  // namespace imacatch::qp
