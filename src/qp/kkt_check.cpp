// Certificates of the QP verdicts on the original data; see include/imacatch/qp/kkt_check.hpp.
#include "imacatch/qp/kkt_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace imacatch::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double lower_of(double v) { return (std::isfinite(v) && std::abs(v) < kInfinity) ? v : -kInf; }
double upper_of(double v) { return (std::isfinite(v) && std::abs(v) < kInfinity) ? v : kInf; }

// One bound or row side pair with activity v, bounds lo / up (cleaned) and multiplier y.
struct Side {
  double lo, up, y;
};

// sigma(y) contribution of one constraint; +inf when y lies on a side without bound.
double support_of(const Side& s) {
  if (s.y > 0.0) return s.up < kInf ? s.y * s.up : kInf;
  if (s.y < 0.0) return s.lo > -kInf ? s.y * s.lo : kInf;
  return 0.0;
}

// The multiplier part on a side without bound (0 when y's side has one).
double wrong_sign_part(const Side& s) {
  if (s.y > 0.0 && !(s.up < kInf)) return s.y;
  if (s.y < 0.0 && !(s.lo > -kInf)) return -s.y;
  return 0.0;
}

Side side_of(const QpView& p, int k, const Eigen::Ref<const Eigen::VectorXd>& yb,
             const Eigen::Ref<const Eigen::VectorXd>& yr) {
  const auto n = static_cast<int>(p.H.rows());
  if (k < n) return {lower_of(p.lb[k]), upper_of(p.ub[k]), yb[k]};
  return {lower_of(p.bl[k - n]), upper_of(p.bu[k - n]), yr[k - n]};
}

// How far x*_j may lie from x_j: the farther bound of a finite box (exact), else max(1, |x_j|)
// (an assumption: x* within the size of x).
double distance_bound(const QpView& p, int j, double xj) {
  const bool lo = std::isfinite(p.lb[j]) && std::abs(p.lb[j]) < kInfinity;
  const bool up = std::isfinite(p.ub[j]) && std::abs(p.ub[j]) < kInfinity;
  if (lo && up) return std::max({p.ub[j] - xj, xj - p.lb[j], 0.0});
  return std::max(1.0, std::abs(xj));
}

}  // namespace

KktResiduals kkt_residuals(const QpView& p, const Eigen::Ref<const Eigen::VectorXd>& x,
                           const Eigen::Ref<const Eigen::VectorXd>& yb,
                           const Eigen::Ref<const Eigen::VectorXd>& yr,
                           Eigen::Ref<Eigen::VectorXd> scratch,
                           const Eigen::Ref<const Eigen::VectorXd>& row_norms) noexcept {
  const auto n = static_cast<int>(p.H.rows());
  const auto m = static_cast<int>(p.A.rows());
  auto hx = scratch.head(n);
  auto aty = scratch.segment(n, n);
  auto ax = scratch.segment(2 * n, m);
  KktResiduals r;
  hx.noalias() = p.H * x;
  aty.setZero();
  if (m > 0) {
    aty.noalias() = p.A.transpose() * yr;
    ax.noalias() = p.A * x;
  }
  // Stationarity H x + g + y_b + Aᵀ y_r against the largest of its terms.
  const double scale = std::max({1.0, hx.lpNorm<Eigen::Infinity>(), p.g.lpNorm<Eigen::Infinity>(),
                                 yb.lpNorm<Eigen::Infinity>(), aty.lpNorm<Eigen::Infinity>()});
  double stat = 0.0;
  long double xhx = 0.0L, gx = 0.0L;
  long double rx = 0.0L;  // sum_j |r_d,j| |x*_j - x_j|_max: bounds r_dᵀ (x* - x), see the header
  for (int j = 0; j < n; ++j) {
    const double rj = std::abs(hx[j] + p.g[j] + yb[j] + aty[j]);
    stat = std::max(stat, rj);
    rx += static_cast<long double>(rj) * distance_bound(p, j, x[j]);
    xhx += static_cast<long double>(x[j]) * hx[j];
    gx += static_cast<long double>(p.g[j]) * x[j];
  }
  r.dual = stat / scale;
  // Primal violation, wrong-sign multipliers and the support function over every constraint.
  long double sigma = 0.0L;
  long double sigma_abs = 0.0L;  // sum |y_k b_k|: sigma's round-off is at most u times it
  long double y_viol = 0.0L;     // sum |y_k| violation_k: how far below f* an infeasible x may be
  double primal = 0.0, wrong = 0.0;
  const bool have_norms = row_norms.size() >= m;
  for (int k = 0; k < n + m; ++k) {
    const Side s = side_of(p, k, yb, yr);
    const double nk = k < n ? 1.0 : (have_norms ? row_norms[k - n] : p.A.row(k - n).norm());
    const double v = k < n ? x[k] : ax[k - n];
    if (nk > 0.0) {
      if (s.lo > -kInf) primal = std::max(primal, (s.lo - v) / nk / std::max(1.0, std::abs(s.lo) / nk));
      if (s.up < kInf) primal = std::max(primal, (v - s.up) / nk / std::max(1.0, std::abs(s.up) / nk));
    }
    const double violation = std::max({0.0, s.lo > -kInf ? s.lo - v : 0.0, s.up < kInf ? v - s.up : 0.0});
    y_viol += static_cast<long double>(std::abs(s.y)) * violation;
    const double bad = wrong_sign_part(s);
    wrong = std::max(wrong, bad * nk);
    if (bad == 0.0) {
      const double term = support_of(s);
      sigma += term;
      sigma_abs += std::abs(term);
    }
  }
  r.primal = primal;
  r.dual_sign = wrong / scale;
  const long double f = 0.5L * xhx + gx;
  const long double d = -0.5L * xhx - sigma;
  r.objective = static_cast<double>(f);
  // The gap bounds |f(x) - f*| only up to sigma's round-off (each y_k b_k is a double product),
  // for an x that violates a constraint, the multipliers times the violations (f(x) may lie
  // that far below f*), and for a y that is not stationary, |r_d|ᵀ |x* - x| (distance_bound):
  // all are counted, so huge multipliers cannot hide an error.
  const long double u = std::numeric_limits<double>::epsilon() / 2;
  const long double err = std::abs(f - d) + u * sigma_abs + y_viol + rx;
  r.gap = static_cast<double>(err / std::max({1.0L, std::abs(f), std::abs(d)}));
  return r;
}

bool kkt_certified(const KktResiduals& r, const KktTolerances& tol) noexcept {
  return r.primal <= tol.primal && r.dual <= tol.dual && r.dual_sign <= tol.dual &&
         r.gap <= tol.gap;
}

FarkasResiduals farkas_residuals(const QpView& p, const Eigen::Ref<const Eigen::VectorXd>& yb,
                                 const Eigen::Ref<const Eigen::VectorXd>& yr,
                                 Eigen::Ref<Eigen::VectorXd> scratch) noexcept {
  const auto n = static_cast<int>(p.H.rows());
  const auto m = static_cast<int>(p.A.rows());
  auto w = scratch.head(n);
  w = yb;
  if (m > 0) w.noalias() += p.A.transpose() * yr;
  FarkasResiduals r;
  r.w1 = w.lpNorm<1>();
  long double sigma = 0.0L;
  for (int k = 0; k < n + m; ++k) sigma += support_of(side_of(p, k, yb, yr));
  r.support = static_cast<double>(sigma);
  return r;
}

bool farkas_certified(const FarkasResiduals& r, double x_scale, double cert_tol) noexcept {
  return r.support < 0.0 && r.w1 * std::max(1.0, x_scale) <= cert_tol * -r.support;
}

}  // namespace imacatch::qp
