// Fixed-position (FP) planner; see fixed_position_planner.hpp.
#include "imacatch/planning/fixed_position_planner.hpp"

#include <algorithm>
#include <cmath>

namespace imacatch::planning {

RestToRestProfile RestToRestProfile::make(double x0, double v0, double x_target, double v_max,
                                          double a_max) noexcept {
  RestToRestProfile p;
  p.A = a_max;
  const double d = x_target - x0;
  const double stop = v0 * std::abs(v0) / (2.0 * a_max);  // signed braking distance
  p.sigma = d - stop >= 0.0 ? 1.0 : -1.0;
  p.w0 = p.sigma * v0;
  const double D = p.sigma * d;
  // 2 wp^2 - w0^2 = 2 a D (ramp w0 -> wp, brake wp -> 0), >= 0 by the choice of sigma.
  double wp = std::sqrt(std::max(0.0, a_max * D + 0.5 * p.w0 * p.w0));
  double cruise = 0.0;
  if (wp > v_max) {
    wp = v_max;
    cruise = std::max(0.0, (D - (2.0 * wp * wp - p.w0 * p.w0) / (2.0 * a_max)) / wp);
  }
  p.wp = wp;
  p.a1 = wp >= p.w0 ? a_max : -a_max;
  p.t1 = std::abs(wp - p.w0) / a_max;
  p.t2 = cruise;
  p.t3 = wp / a_max;
  return p;
}

double RestToRestProfile::velocity(double s) const noexcept {
  double w = 0.0;
  if (s < t1) {
    w = w0 + a1 * s;
  } else if (s < t1 + t2) {
    w = wp;
  } else if (s < t1 + t2 + t3) {
    w = wp - A * (s - t1 - t2);
  }
  return sigma * w;
}

FixedPositionPlanner::FixedPositionPlanner(const PlannerConfig& config) : cfg_(config) {
  cfg_.validate();
  plan_.v.setZero(6, cfg_.T_max);
}

PlanStatus FixedPositionPlanner::plan(const ReferenceState& now, const CatchTarget& target) noexcept {
  if (!std::isfinite(target.t_c) || !target.position.allFinite() || !now.x.allFinite() ||
      !now.v.allFinite()) {
    make_braking_plan(now, cfg_, plan_);
    return PlanStatus::hold;
  }
  const PlannerLimits& L = cfg_.limits;
  RestToRestProfile prof[6];
  double longest = 0.0;
  for (int a = 0; a < 6; ++a) {
    const double goal = a < 3 ? target.position(a) : orientation_goal(target, cfg_, a - 3);
    const double xt = std::clamp(goal, L.x_min(a), L.x_max(a));
    prof[a] = RestToRestProfile::make(now.x(a), now.v(a), xt, L.v_max(a), L.a_max(a));
    longest = std::max(longest, prof[a].duration());
  }
  const double dt = cfg_.dt_p;
  const double horizon = std::max(longest, target.t_c - now.t);
  const int T = std::clamp(static_cast<int>(std::ceil(horizon / dt - 1e-9)), 1, cfg_.T_max);
  for (int a = 0; a < 6; ++a)
    for (int i = 0; i < T; ++i) plan_.v(a, i) = prof[a].velocity((i + 1) * dt);
  plan_.T = T;
  plan_.t0 = now.t;
  plan_.dt = dt;
  plan_.x0 = now.x;
  plan_.v0 = now.v;
  arrival_ = now.t + longest;
  return arrival_ > target.t_c + 1e-9 ? PlanStatus::late : PlanStatus::catch_plan;
}

}  // namespace imacatch::planning
