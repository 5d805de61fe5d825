#pragma once
// The velocity-matching (VM) pre-catching planner, paper eq:general_QP_formulation: minimise the
// terminal velocity mismatch 1/2 |xdot_r^{t_c} - xdot_o^{t_c}|^2 subject to the catch position
// (hard, Euler integration), the position box, velocity (eq:vel_lim_plan, eq:plannerlimit) and
// acceleration limits, over T_p samples until t_c. The problem separates per axis; each of the 6
// axes is one qp::AxisPlannerQp (warm-started over the shrinking horizons).
//
// Horizon: T_p = ceil(tau / Delta t_p) with tau = t_c - t (receding, from the estimator) and the
// samples stretched to dt = tau / T_p <= Delta t_p so that the last one ends exactly at t_c
// (T_p capped at T_max, beyond which dt > Delta t_p). Linear axes aim at the catching point with
// the object's velocity; orientation axes at orientation_target with zero velocity (basket held
// horizontal). Re-planned every Delta t_p from the 1 kHz reference state (ReferenceInterpolator).
// Regulariser: qp::AxisPlannerQp's rho (PlannerConfig::rho) for uniqueness and smooth re-plans.
//
// Infeasible axis (catch point outside the box or out of reach in time): the target is clamped to
// the nearest reachable point (reachable displacement within the limits, inside the box) and
// re-solved: status nearest_feasible. If that fails too, or there is no usable target: a braking
// plan (hold): status hold. plan() allocates, throws and logs nothing.
// Measured (imacatch plan on the drops): the last 1-5 plans of a run are typically
// nearest_feasible by a fraction of a millimetre: the axis is saturated at v_max and the 1 kHz
// trapezoid reference lags the Euler plan by dt (v_prev - v_i) / 2 per accelerating sample, which
// a saturated axis cannot make up; the residual at t_c was 0.2-1.3 mm (3 mm on a 2-D throw).
// Axes at rest on their target with zero target velocity skip the QP (v = 0 is the optimum).
// Each axis first tries the closed form of qp/axis_closed_form.hpp (certified optimum when only
// acceleration rows and the terminal velocity row are active). Solver warm starts otherwise: the previous tick's working
// set; for the first plan (no plan yet) and for nearest-feasible re-solves the active constraints
// of a closed-form kinematic envelope with the best reachable terminal velocity
// (kinematic_bound.hpp); on a re-plan also that envelope when it is the only feasible sequence
// ending at that velocity (the velocity match out of reach because of the displacement, not of
// v_max) and stays inside the position box; for a first plan whose terminal velocity points away
// from a box side the target is near, a descent to that side, a sample at rest and the fastest
// climb (box_climb_guess). A target outside the closed-form reachable displacement, or a state
// from which no sequence stays in the position box (kinematic_bound.hpp, lowest_rising_position),
// skips the (certainly infeasible) QP.
#include "imacatch/planning/plan_types.hpp"
#include "imacatch/qp/axis_planner_qp.hpp"

#include <array>

namespace imacatch::planning {

struct AxisOutcome {
  qp::Status status = qp::Status::not_solved;  // of the last solve on this axis
  bool clamped = false;                        // target moved to the nearest reachable point
  bool braking = false;                        // fell back to braking
};

class VelocityMatchingPlanner {
public:
  explicit VelocityMatchingPlanner(const PlannerConfig& config = {});

  // One planner tick at now.t (now = the interpolator's reference state).
  PlanStatus plan(const ReferenceState& now, const CatchTarget& target) noexcept;
  // No usable target: brake to rest.
  PlanStatus hold(const ReferenceState& now) noexcept;
  // Forget the current plan (next plan() never freezes) and the solvers' warm starts.
  void reset() noexcept;

  const Plan& current_plan() const noexcept { return plan_; }
  bool has_plan() const noexcept { return has_plan_; }
  const PlannerConfig& config() const noexcept { return cfg_; }
  // Of the last plan() that solved QPs:
  const qp::AxisPlannerProblem& problem(int axis) const noexcept { return problems_[axis]; }
  const qp::AxisPlannerQp& axis_qp(int axis) const noexcept { return qps_[axis]; }
  const AxisOutcome& outcome(int axis) const noexcept { return outcomes_[axis]; }
  double last_solve_time_s() const noexcept { return solve_time_s_; }  // sum over the 6 axes
  bool last_solved() const noexcept { return solved_; }  // false for frozen / hold ticks

private:
  void first_plan_warm_start(int axis) noexcept;

  PlannerConfig cfg_;
  std::array<qp::AxisPlannerQp, 6> qps_;
  std::array<qp::AxisPlannerProblem, 6> problems_{};
  std::array<AxisOutcome, 6> outcomes_{};
  Plan plan_;
  Eigen::VectorXd guess_;  // T_max: kinematic-envelope warm start of first / clamped solves
  Eigen::VectorXd scratch_;  // T_max: plateau_guess's increments
  bool has_plan_ = false;
  bool solved_ = false;
  double solve_time_s_ = 0.0;
};

}  // namespace imacatch::planning
