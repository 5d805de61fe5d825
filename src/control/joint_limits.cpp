#include "imacatch/error.hpp"
#include "imacatch/control/joint_limits.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace imacatch::control {

JointLimits::JointLimits(const JointLimitsConfig& cfg) : cfg_(cfg) {
  const auto fail = [](const std::string& what) { throw ConfigError("JointLimitsConfig", what); };
  if (!std::isfinite(cfg.position_margin_rad) || cfg.position_margin_rad < 0.0) fail("position_margin_rad must be finite and >= 0");
  if (!std::isfinite(cfg.velocity_scale) || cfg.velocity_scale <= 0.0 || cfg.velocity_scale > 1.0) fail("velocity_scale must be in (0, 1]");
  if (!std::isfinite(cfg.acceleration_scale) || cfg.acceleration_scale <= 0.0 || cfg.acceleration_scale > 1.0)
    fail("acceleration_scale must be in (0, 1]");
  if (!std::isfinite(cfg.return_rate_per_s) || cfg.return_rate_per_s <= 0.0) fail("return_rate_per_s must be finite and > 0");
  for (int i = 0; i < 7; ++i) {
    char buf[8];
    std::snprintf(buf, sizeof(buf), "[%d]", i);
    const std::string j(buf);
    if (!std::isfinite(cfg.q_min(i)) || !std::isfinite(cfg.q_max(i))) fail("q_min/q_max" + j + " must be finite");
    if (cfg.q_max(i) - cfg.q_min(i) <= 2.0 * cfg.position_margin_rad)
      fail("q_max" + j + " - q_min" + j + " must exceed twice position_margin_rad");
    if (!std::isfinite(cfg.dq_max(i)) || cfg.dq_max(i) <= 0.0) fail("dq_max" + j + " must be finite and > 0");
    if (!std::isfinite(cfg.ddq_max(i)) || cfg.ddq_max(i) <= 0.0) fail("ddq_max" + j + " must be finite and > 0");
  }
  q_lo_ = cfg.q_min.array() + cfg.position_margin_rad;
  q_hi_ = cfg.q_max.array() - cfg.position_margin_rad;
  dq_lim_ = cfg.velocity_scale * cfg.dq_max;
  ddq_lim_ = cfg.acceleration_scale * cfg.ddq_max;
}

namespace {
// Largest speed v applied this tick from which the joint, decelerating at a every tick
// afterwards, covers at most d: sum_k (v - k a dt) dt = v^2 / (2a) + v dt / 2 <= d.
double braking_speed(double a, double dt, double d) noexcept {
  const double h = 0.5 * a * dt;
  return -h + std::sqrt(h * h + 2.0 * a * d);
}
}  // namespace

// The position rows (with braking and return) intersected with the velocity box, for joint i.
bool JointLimits::position_velocity_rows(int i, double q_prev, double dt, double& lo, double& hi) const noexcept {
  bool plain = true;
  const double v = dq_lim_(i), a = ddq_lim_(i);
  // Position row, upper side.
  const double d_hi = q_hi_(i) - q_prev;
  if (d_hi >= 0.0) {
    hi = std::min(d_hi / dt, braking_speed(a, dt, d_hi));
  } else {
    hi = cfg_.return_rate_per_s * d_hi;  // < 0: move back inside
    plain = false;
  }
  // Position row, lower side.
  const double d_lo = q_prev - q_lo_(i);
  if (d_lo >= 0.0) {
    lo = -std::min(d_lo / dt, braking_speed(a, dt, d_lo));
  } else {
    lo = -cfg_.return_rate_per_s * d_lo;  // > 0
    plain = false;
  }
  // Intersect with the velocity box; clip (not empty) if the return asks for more than v.
  hi = std::clamp(hi, -v, v);
  lo = std::clamp(lo, -v, v);
  if (lo > hi) {  // cannot happen with q_lo < q_hi, kept for safety against rounding
    lo = hi = 0.5 * (lo + hi);
    plain = false;
  }
  return plain;
}

// eq:qp_constraints (with the braking and return rules of the header).
bool JointLimits::compute(const Vec7& q_prev, const Vec7& dq_prev, double dt, Vec7& lb, Vec7& ub) const noexcept {
  bool plain = true;
  for (int i = 0; i < 7; ++i) {
    const double a = ddq_lim_(i);
    double lo = 0.0, hi = 0.0;
    if (!position_velocity_rows(i, q_prev(i), dt, lo, hi)) plain = false;
    // Acceleration row around the previous optimum velocity.
    const double a_lo = dq_prev(i) - a * dt, a_hi = dq_prev(i) + a * dt;
    if (hi < a_lo) {
      lo = hi = a_lo;  // decelerate as fast as allowed towards the box
      plain = false;
    } else if (lo > a_hi) {
      lo = hi = a_hi;
      plain = false;
    } else {
      lo = std::max(lo, a_lo);
      hi = std::min(hi, a_hi);
    }
    lb(i) = lo;
    ub(i) = hi;
  }
  return plain;
}

}  // namespace imacatch::control
