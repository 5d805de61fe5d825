// Closed-form reachable terminal velocity of one planner axis (derivation in kinematic_bound.hpp).
#include "imacatch/planning/kinematic_bound.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace imacatch::planning {
namespace {

// Largest u with S_min(u) <= D (D = d / dt); returns false when even the lowest u is too high.
bool highest(int T, double v0, double D, double V, double delta, double& u_hi) noexcept {
  auto L = [&](int i) { return std::max(-V, v0 - (i + 1) * delta); };
  auto c = [&](int i) { return (T - 1 - i) * delta; };
  const double u_top = std::min(V, v0 + T * delta);
  const double u_bot = std::max(-V, v0 - T * delta);
  if (u_bot > u_top) return false;
  auto S = [&](double u) {
    double s = 0.0;
    for (int i = 0; i < T; ++i) s += std::max(L(i), u - c(i));
    return s;
  };
  const double tol = 1e-12 * std::max(1.0, std::abs(D));
  if (S(u_bot) > D + tol) return false;
  if (S(u_top) <= D) {
    u_hi = u_top;
    return true;
  }
  // Pieces: terms i >= k active for u in [b_k, b_{k-1}], b_i = L_i + c_i decreasing in i.
  double sumL = 0.0;
  for (int i = 0; i < T; ++i) sumL += L(i);
  double sum_c_active = 0.0, sumL_inactive = sumL;
  for (int k = T - 1; k >= 0; --k) {
    sum_c_active += c(k);
    sumL_inactive -= L(k);
    const double u = (D - sumL_inactive + sum_c_active) / (T - k);
    const double b_k = L(k) + c(k);
    const double b_prev = k > 0 ? L(k - 1) + c(k - 1) : std::numeric_limits<double>::infinity();
    const double eps = 1e-12 * (1.0 + std::abs(u));
    if (u >= b_k - eps && u <= b_prev + eps) {
      u_hi = std::clamp(u, u_bot, u_top);
      return true;
    }
  }
  u_hi = u_bot;  // numerically at the lowest piece
  return true;
}

}  // namespace

TerminalVelocityRange reachable_terminal_velocity(int T, double dt, double v0, double d,
                                                  double v_max, double a_max) noexcept {
  TerminalVelocityRange r;
  if (T < 1 || !(dt > 0.0)) return r;
  const double delta = a_max * dt;
  double hi = 0.0, lo_neg = 0.0;
  if (!highest(T, v0, d / dt, v_max, delta, hi)) return r;
  if (!highest(T, -v0, -d / dt, v_max, delta, lo_neg)) return r;
  r.lo = -lo_neg;
  r.hi = hi;
  r.feasible = r.lo <= r.hi + 1e-12;
  return r;
}

double best_terminal_velocity(int T, double dt, double v0, double d, double v_max, double a_max,
                              double v_target) noexcept {
  const TerminalVelocityRange r = reachable_terminal_velocity(T, dt, v0, d, v_max, a_max);
  if (!r.feasible) return std::numeric_limits<double>::quiet_NaN();
  return std::clamp(v_target, r.lo, std::max(r.lo, r.hi));
}

namespace {
// sum_{i=0}^{T-1} min(V, v0 + (i+1) delta) in closed form: the first k terms ramp (v0 + (i+1) delta
// < V), the remaining T - k sit at V.
double ramp_sum(int T, double v0, double V, double delta) noexcept {
  const double steps = (V - v0) / delta - 1.0;  // the ramp's terms: i < steps
  double k = 0.0;
  if (steps > 0.0) k = steps >= T ? T : std::ceil(steps);
  double s = 0.0;
  if (k > 0.0) s += k * v0 + delta * (k * (k + 1.0) / 2.0);
  if (k < T) s += (T - k) * V;
  return s;
}
}  // namespace

void reachable_displacement(int T, double dt, double v0, double v_max, double a_max, double& d_lo,
                            double& d_hi) noexcept {
  d_lo = d_hi = 0.0;
  if (T < 1) return;
  const double delta = a_max * dt;
  d_hi = dt * ramp_sum(T, v0, v_max, delta);
  d_lo = -dt * ramp_sum(T, -v0, v_max, delta);
}

double lowest_rising_position(int T, double dt, double x0, double v0, double v_max, double a_max) noexcept {
  const double delta = a_max * dt;
  if (T < 2 || !(delta > 0.0)) return x0;
  // Samples i = 0..k-1 still move down: v0 + (i+1) delta < 0; the lowest point is after the last
  // of them (at most T - 1 constrained samples), or after sample 0 if none moves down.
  const double k = v0 < 0.0 ? std::min(std::ceil(-v0 / delta) - 1.0, static_cast<double>(T - 1)) : 0.0;
  if (!(k > 0.0)) return x0 + dt * std::min(v_max, v0 + delta);
  return x0 + dt * (k * v0 + delta * k * (k + 1.0) / 2.0);
}

}  // namespace imacatch::planning
