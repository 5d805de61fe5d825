// PlannerConfig validation and the braking (hold) plan.
#include "imacatch/error.hpp"
#include "imacatch/planning/plan_types.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace imacatch::planning {
namespace {

void require(bool ok, const char* field, const char* what, int index = -1) {
  if (ok) return;
  const std::string f = std::string("PlannerConfig.") + field;
  throw ConfigError(index >= 0 ? f + "[" + std::to_string(index) + "]" : f, what);
}

}  // namespace

void PlannerConfig::validate() const {
  require(std::isfinite(dt_p) && dt_p > 0.0, "dt_p", "must be > 0");
  require(std::isfinite(rho) && rho > 0.0, "rho", "must be > 0");
  require(T_max >= 1 && T_max <= 2000, "T_max", "must be in [1, 2000]");
  require(std::isfinite(t_freeze) && t_freeze >= 0.0, "t_freeze", "must be >= 0");
  require(orientation_target.allFinite(), "orientation_target", "must be finite");
  for (int a = 0; a < 6; ++a) {
    require(std::isfinite(limits.v_max(a)) && limits.v_max(a) > 0.0, "limits.v_max", "must be > 0", a);
    require(std::isfinite(limits.a_max(a)) && limits.a_max(a) > 0.0, "limits.a_max", "must be > 0", a);
    require(!std::isnan(limits.x_min(a)) && !std::isnan(limits.x_max(a)) &&
                limits.x_min(a) < limits.x_max(a),
            "limits.x_min/x_max", "must satisfy x_min < x_max", a);
  }
}

void cap_corner_speed(PlannerLimits& limits, int first, int n, double norm_max) {
  if (first < 0 || n < 0 || first + n > 6) throw ConfigError("cap_corner_speed.axes", "must lie within the 6 planner axes");
  if (!(norm_max > 0.0) || !std::isfinite(norm_max)) throw ConfigError("cap_corner_speed.norm_max", "must be finite and > 0");
  auto v = limits.v_max.segment(first, n);
  const double corner = v.norm();
  if (corner > norm_max) v *= norm_max / corner;
}

void make_braking_plan(const ReferenceState& now, const PlannerConfig& c, Plan& plan) noexcept {
  const double dt = c.dt_p;
  int T = 1;
  for (int a = 0; a < 6; ++a) {
    const int n = static_cast<int>(std::ceil(std::abs(now.v(a)) / (c.limits.a_max(a) * dt) - 1e-12));
    T = std::max(T, n);
  }
  T = std::min(T, static_cast<int>(plan.v.cols()));
  plan.T = T;
  plan.t0 = now.t;
  plan.dt = dt;
  plan.x0 = now.x;
  plan.v0 = now.v;
  for (int a = 0; a < 6; ++a) {
    const double dv = c.limits.a_max(a) * dt;
    const double v = now.v(a);
    for (int i = 0; i < T; ++i) {
      const double m = std::max(std::abs(v) - (i + 1) * dv, 0.0);
      plan.v(a, i) = std::copysign(m, v);
    }
  }
}

}  // namespace imacatch::planning
