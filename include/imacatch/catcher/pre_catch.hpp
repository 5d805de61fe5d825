#pragma once
// The pre-catch chain's one owner (sec:estimator, sec:vm_planner): the Kalman filter with its
// initial guess, the measurement update, the catch prediction (with the optional first-stage
// choice of the catching height), the planner the method names (VM, FP step, FP time-optimal) and
// the 100 Hz -> 1 kHz interpolation. The catching pipeline runs it every tick; `imacatch plan`
// runs the same object open loop, so the two cannot drift apart. Real-time: no allocation, no
// throw, no log after construction.
#include <variant>

#include "imacatch/catcher/pipeline_types.hpp"
#include "imacatch/planning/fixed_position_planner.hpp"

namespace imacatch::catcher {

class PreCatch {
public:
  // Uses the estimation, catching, planning and FP-profile fields of cfg and cfg.method.prc.
  explicit PreCatch(const PipelineConfig& cfg);

  // The reference starts at rest at `start` (the catching point at the first tick).
  void reset(const planning::ReferenceState& start) noexcept;
  // One object measurement into the filter.
  void measure(const ObjectMeasurement& m) noexcept;
  // The filter's state in world coordinates into s (has_estimate, ball_est_m); on a planner tick
  // also the catch prediction (has_prediction, prediction, catch_height_m).
  void estimate(double t_s, bool planner_tick, PipelineState& s) noexcept;
  // On a planner tick with a prediction ahead of t_s: re-plan from the interpolated reference
  // (replanned, plan_status, plans, last_plan_solve_s); then the reference at t_s.
  void plan(double t_s, bool planner_tick, PipelineState& s) noexcept;
  // The previous position with zero velocity from t_s on (PreImpact::hold).
  void hold(double t_s) noexcept;

  const planning::ReferenceState& reference() const noexcept { return ref_now_; }
  planning::ReferenceState sample(double t_s) const noexcept { return interp_.sample(t_s); }
  // A VM (or time-optimal FP) plan was loaded and the interpolated trajectory ends before t_s.
  bool plan_over(double t_s) const noexcept { return plan_loaded_ && interp_.past_end(t_s); }
  int rejected_measurements() const noexcept;
  int accepted_measurements() const noexcept;
  int outlier_measurements() const noexcept;
  const planning::VelocityMatchingPlanner& velocity_matching() const noexcept { return vm_; }
  const planning::Plan* last_plan() const noexcept { return last_plan_; }
  // The first-stage catching-height choice, once made (catch_height_auto).
  const planning::CatchHeightResult* catch_height_choice() const noexcept { return height_chosen_ ? &height_ : nullptr; }

private:
  void choose_catch_height(double t_s, PipelineState& s) noexcept;

  using Filter1 = estimation::KalmanFilter1D;
  using Filter2 = estimation::KalmanFilter2D;
  using Filter3 = estimation::KalmanFilter3D;

  PipelineConfig cfg_;
  std::variant<Filter1, Filter2, Filter3> kf_;
  estimation::CatchPredictor predictor_;
  planning::CatchHeightSelector height_selector_;
  planning::VelocityMatchingPlanner vm_;
  planning::FixedPositionPlanner fp_;
  planning::ReferenceInterpolator interp_;
  planning::ReferenceState ref_now_;
  const planning::Plan* last_plan_ = nullptr;
  planning::CatchHeightResult height_;
  bool height_chosen_ = false;
  bool plan_loaded_ = false;  // a VM (or time-optimal FP) plan drives the interpolator
};

}  // namespace imacatch::catcher
