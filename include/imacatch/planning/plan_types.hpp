#pragma once
// Value types of the pre-catching (PRC) planners: the robot's 6-D reference state, the catch
// target, the planned velocity sequence, the planner limits and settings.
//
// 6-D coordinates: [x, y, z] of the catching point (world = robot base frame, m) and a 3-vector
// of orientation coordinates (rad; the caller's choice, e.g. the rotation vector of R_d0' R, so
// that the horizontal basket is orientation_target = 0). Velocities: m/s and rad/s.
#include <Eigen/Core>

#include <cmath>
#include <limits>
#include <string_view>

namespace imacatch::planning {

using Vec6 = Eigen::Matrix<double, 6, 1>;

struct ReferenceState {
  double t = 0.0;
  Vec6 x = Vec6::Zero();
  Vec6 v = Vec6::Zero();
};

// What the planners aim at: the object's catching point and velocity at the absolute time t_c.
struct CatchTarget {
  double t_c = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // x_o^{t_c}
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // xdot_o^{t_c}
  // Orientation coordinates to reach at t_c (with zero angular velocity); NaN: the planner's
  // PlannerConfig::orientation_target (the horizontal basket).
  Eigen::Vector3d orientation = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
};

// A plan over T samples of dt from (t0, x0, v0): v.col(i) is the velocity of sample i
// (eq:planner_vectors: xdot_r^{i}, ..., xdot_r^{i+T_p-1}), reached at t0 + (i+1) dt by the 1 kHz
// interpolation; the Euler positions are x_{i+1} = x_i + dt v_i.
struct Plan {
  int T = 0;
  double t0 = 0.0, dt = 0.01;
  Vec6 x0 = Vec6::Zero(), v0 = Vec6::Zero();
  Eigen::Matrix<double, 6, Eigen::Dynamic> v;  // capacity T_max columns, allocated once
  double t_end() const noexcept { return t0 + T * dt; }
  Vec6 euler_end() const noexcept { return x0 + dt * v.leftCols(T).rowwise().sum(); }
};

struct PlannerLimits {
  Vec6 v_max = (Vec6() << 1.0, 1.0, 1.0, 2.5, 2.5, 2.5).finished();     // eq:plannerlimit
  Vec6 a_max = (Vec6() << 6.0, 6.0, 6.0, 25.0, 25.0, 25.0).finished();  // sec:exp:robotparams
  // Position box x_R^min, x_R^max (eq:general_QP_formulation): the catching region around the
  // testbed's start point (0.45, 0, 0.47); z down to 0.22 m = 0.35 m catch - 0.13 m d_lim.
  Vec6 x_min = (Vec6() << 0.25, -0.65, 0.22, -3.2, -3.2, -3.2).finished();
  Vec6 x_max = (Vec6() << 0.75, 0.65, 0.85, 3.2, 3.2, 3.2).finished();
};

// The planner plans each axis on its own, so a plan's speed can reach the corner of the per-axis
// box, sqrt(sum v_max_i^2) over the axes that move (sqrt(3) m/s for three linear axes at 1 m/s,
// above Franka's 1.7 m/s). Scales v_max of the n axes starting at `first` down by one common
// factor so that this corner is at most norm_max; unchanged if it already is (one axis at 1 m/s,
// two at sqrt(2) m/s). Throws ConfigError on a bad range or a norm_max that is not > 0.
void cap_corner_speed(PlannerLimits& limits, int first, int n, double norm_max);

struct PlannerConfig {
  double dt_p = 0.01;  // Delta t_p (sec:exp:robotparams)
  PlannerLimits limits;
  // Smoothing regulariser of qp::AxisPlannerQp (rho/2 sum (v_i - v_{i-1})^2): makes the solution
  // unique and re-plans smooth. Its pull on the terminal velocity is O(rho a_max dt_p): 1e-5
  // leaves the velocity match within ~1e-6 m/s of the unregularised optimum.
  double rho = 1e-5;
  int T_max = 150;  // samples: a catch up to 1.5 s ahead at full resolution (beyond: dt stretched)
  // Final approach: with less than this left to t_c the current plan is kept. Why: a re-plan
  // with tau < Delta t_p has one sample of length tau, whose hard terminal constraint must absorb
  // the 1 kHz interpolation's residual (up to a_max Delta t_p^2 / 2 = 0.3 mm) at a velocity change
  // of at most a_max tau: for tau < 0.3 mm * 2 / (a_max tau) it is infeasible and would fall back
  // to nearest_feasible or braking. What the frozen window can cost instead: in tau <= 10 ms a
  // newer estimate moves the ballistic catch point by at most |delta v_o| tau (~0.1 mm for the
  // filter's 0.02 m/s velocity error), below the residual. At most one re-plan is skipped
  // (re-plans run every Delta t_p); it is logged as `frozen`.
  double t_freeze = 0.01;
  Eigen::Vector3d orientation_target = Eigen::Vector3d::Zero();  // horizontal basket

  void validate() const;  // throws ConfigError("PlannerConfig.<field>: ...")
};

// Orientation coordinate i (0..2) the plan aims at: the target's own if it has one, else the
// configuration's orientation_target.
inline double orientation_goal(const CatchTarget& t, const PlannerConfig& c, int i) noexcept {
  return std::isfinite(t.orientation(i)) ? t.orientation(i) : c.orientation_target(i);
}

// Every re-plan's status is logged (log.csv plan_status) and counted (metrics.json
// plan_status_counts): a relaxed catch constraint is never silent.
enum class PlanStatus {
  catch_plan,        // "catch": eq:general_QP_formulation solved on every axis, hard catch constraint met
  nearest_feasible,  // catch point unreachable on some axis: planned to the nearest reachable one
                     // (the hard constraint x(t_c) = x_o^{t_c} relaxed on that axis)
  hold,              // no usable target (non-finite, or t_c already past): braking to rest at a_max
  infeasible,        // some axis infeasible even towards the nearest reachable point: braking
  frozen,            // final approach (t_c - t < t_freeze): the previous plan is kept
  late,              // FP: the catch point is reached only after t_c
};

constexpr std::string_view to_string(PlanStatus s) noexcept {
  switch (s) {
    case PlanStatus::catch_plan: return "catch";
    case PlanStatus::nearest_feasible: return "nearest_feasible";
    case PlanStatus::hold: return "hold";
    case PlanStatus::infeasible: return "infeasible";
    case PlanStatus::frozen: return "frozen";
    case PlanStatus::late: return "late";
  }
  return "unknown";
}

// A braking plan: every axis decelerates at a_max to rest (always within the limits).
void make_braking_plan(const ReferenceState& now, const PlannerConfig& c, Plan& plan) noexcept;

}  // namespace imacatch::planning
