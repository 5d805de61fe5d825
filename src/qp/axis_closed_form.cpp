// Closed-form optimum of one planner axis; derivation in axis_closed_form.hpp.
#include "imacatch/qp/axis_closed_form.hpp"

#include "imacatch/qp/status.hpp"

#include <cmath>

namespace imacatch::qp {
namespace {

bool bounded(double v) { return std::isfinite(v) && std::abs(v) < kInfinity; }

bool valid(const AxisPlannerProblem& p, Eigen::Index capacity) {
  const double vals[] = {p.dt, p.x0, p.v_prev, p.x_target, p.v_target, p.rho};
  for (double v : vals) {
    if (!std::isfinite(v)) return false;
  }
  if (std::isnan(p.x_min) || std::isnan(p.x_max) || std::isnan(p.v_max) || std::isnan(p.a_max)) {
    return false;
  }
  return p.T >= 2 && p.T <= capacity && p.dt > 0.0 && p.rho > 0.0 && p.v_max > 0.0 &&
         p.a_max > 0.0 && p.x_min <= p.x_target && p.x_target <= p.x_max;
}

// (a_0, mu) of (1) with (2a) (side = 0) or (2b) (side = +-1, u = -side v_max).
bool stationary_coefficients(const AxisPlannerProblem& p, int side, double& a0, double& mu) {
  const double T = p.T, rho = p.rho, vp = p.v_prev;
  const double D = (p.x_target - p.x0) / p.dt;
  // Row (1): c11 a_0 - c12 mu = r1.
  const double c11 = T * (T + 1.0) / 2.0, c12 = (T - 1.0) * T * (T + 1.0) / 6.0;
  const double r1 = D - T * vp;
  double c21 = T, c22 = T * (T - 1.0) / 2.0, r2 = -side * p.v_max - vp;  // (2b)
  if (side == 0) {                                                        // (2a)
    c21 += rho;
    c22 += rho * T;
    r2 = p.v_target - vp;
  }
  const double det = -c11 * c22 + c12 * c21;
  if (!(std::abs(det) > 0.0)) return false;
  a0 = (-r1 * c22 + c12 * r2) / det;
  mu = (c11 * r2 - c21 * r1) / det;
  return std::isfinite(a0) && std::isfinite(mu);
}

// One pass over the samples: v_i = v_prev + (i+1) a_0 - mu i(i+1)/2 (the terminal sample exactly
// on its bound when pinned) and the planner cost; false at the first inequality row it violates
// (exact, no tolerance; the pinned terminal velocity row excluded).
bool evaluate(const AxisPlannerProblem& p, int side, double a0, double mu,
              Eigen::Ref<Eigen::VectorXd> v, double& cost) {
  const double x_lo = bounded(p.x_min) ? p.x_min : -kInfinity;
  const double x_up = bounded(p.x_max) ? p.x_max : kInfinity;
  const double v_lim = bounded(p.v_max) ? p.v_max : kInfinity;
  const double dv = bounded(p.a_max) ? p.dt * p.a_max : kInfinity;
  const int T = p.T;
  double prev = p.v_prev, x = p.x0, acc2 = 0.0;
  for (int i = 0; i < T; ++i) {
    const bool last = i + 1 == T;
    const double vi = last && side != 0 ? -side * p.v_max
                                        : p.v_prev + (i + 1.0) * a0 - mu * (i * (i + 1.0) / 2.0);
    const double a = vi - prev;
    x += p.dt * vi;
    const bool ok = std::abs(a) <= dv && ((last && side != 0) || std::abs(vi) <= v_lim) &&
                    (last || (x >= x_lo && x <= x_up));
    if (!ok) return false;  // not a KKT point of this working set
    v[i] = vi;
    acc2 += a * a;
    prev = vi;
  }
  cost = 0.5 * (prev - p.v_target) * (prev - p.v_target) + 0.5 * p.rho * acc2;
  return true;
}

}  // namespace

bool solve_axis_closed_form(const AxisPlannerProblem& p, Eigen::Ref<Eigen::VectorXd> v,
                            AxisClosedForm& out) noexcept {
  if (!valid(p, v.size())) return false;
  double a0 = 0.0, mu = 0.0, cost = 0.0;
  const int T = p.T;
  // 1. No row active, unless its terminal velocity v_{T-1} already leaves the velocity box.
  if (!stationary_coefficients(p, 0, a0, mu)) return false;
  const double v_end = p.v_prev + T * a0 - mu * (T * (T - 1.0) / 2.0);
  int side = 0;
  if (bounded(p.v_max) && std::abs(v_end) > p.v_max) side = v_end < 0.0 ? 1 : -1;
  if (side == 0) {
    if (!evaluate(p, 0, a0, mu, v, cost)) return false;
    out = AxisClosedForm{0, cost};
    return true;
  }
  // 2. Only the terminal velocity row, on the side the free candidate leaves it.
  if (!stationary_coefficients(p, side, a0, mu)) return false;
  if (!evaluate(p, side, a0, mu, v, cost)) return false;
  const double a_last = v[T - 1] - v[T - 2];
  const double nu = side * ((v[T - 1] - p.v_target) + p.rho * (a_last - mu));
  if (!(nu >= 0.0)) return false;
  out = AxisClosedForm{side, cost};
  return true;
}

}  // namespace imacatch::qp
