#pragma once
// The fixed-position (FP) pre-catching planner of the experiments (sec:experiments, notation):
// go to the predicted catching point and wait there with zero velocity. Per axis, the
// time-optimal move from the current reference state to the target at rest under the same
// velocity and acceleration limits as VM (accelerate, cruise at v_max, brake), sampled at
// Delta t_p into a Plan for the same 1 kHz interpolation; after arrival the plan holds. The
// target is clamped into the position box. Re-planned every Delta t_p as the estimate changes.
// Status late when some axis arrives after t_c. plan() allocates, throws and logs nothing.
#include "imacatch/planning/plan_types.hpp"

namespace imacatch::planning {

// Time-optimal rest-to-target profile of one axis from (x0, v0): velocity at time s >= 0.
struct RestToRestProfile {
  double sigma = 1.0;  // direction of the move
  double w0 = 0.0, wp = 0.0, A = 1.0;
  double t1 = 0.0, t2 = 0.0, t3 = 0.0;  // ramp to wp, cruise, brake
  double a1 = 0.0;                      // ramp acceleration (signed, in the sigma frame)
  static RestToRestProfile make(double x0, double v0, double x_target, double v_max, double a_max) noexcept;
  double velocity(double s) const noexcept;
  double duration() const noexcept { return t1 + t2 + t3; }
};

class FixedPositionPlanner {
public:
  explicit FixedPositionPlanner(const PlannerConfig& config = {});
  PlanStatus plan(const ReferenceState& now, const CatchTarget& target) noexcept;
  const Plan& current_plan() const noexcept { return plan_; }
  double arrival_time() const noexcept { return arrival_; }  // absolute, slowest axis

private:
  PlannerConfig cfg_;
  Plan plan_;
  double arrival_ = 0.0;
};

}  // namespace imacatch::planning
