#pragma once
// Joint position, velocity and acceleration limits of eq:qp_constraints as one box on qdot,
// shared by every level of the HQP:
//
//   q_min <= q_{t-dt} + qdot dt <= q_max,   qdot_min <= qdot <= qdot_max,
//   qddot_min <= (qdot - qdot_{t-dt}) / dt <= qddot_max,
//
// with q_{t-dt}, qdot_{t-dt} the previous optimum (q*, qdot*), as in the paper.
//
// Two additions, both needed to keep the box non-empty (the paper's Stability section: "stability
// is ensured also in the case in which the initial conditions lie outside of the feasible region,
// resulting in a continuous transition towards such region"):
//  1. Braking (viability): the position row alone lets qdot reach a limit in one tick, which the
//     acceleration row then cannot stop. The upper bound from the position limit is therefore also
//     capped by the speed from which the joint can still stop before the (margin-shrunk) limit at
//     the acceleration limit, in discrete time: v^2 / (2 a) + v dt / 2 <= d, d = q_max - q_{t-dt}
//     (the continuous sqrt(2 a d) overshoots by ~ v dt / 2; same for q_min).
//  2. Outside the box: if q_{t-dt} is already beyond a limit, the position bound becomes a return
//     at rate return_rate (qdot <= -return_rate (q_{t-dt} - q_max), continuous with 1. at d = 0),
//     clipped to the velocity box; if the remaining position/velocity box does not meet the
//     acceleration box (e.g. qdot_{t-dt} beyond qdot_max), the box collapses onto the edge of the
//     acceleration box nearest to it: the return is continuous, at the acceleration limit.
// So the box is never empty, and every step moves towards the feasible region.
//
// Real-time: compute() does not allocate or throw.
#include <Eigen/Core>

#include "imacatch/control/robot_model.hpp"

namespace imacatch::control {

struct JointLimitsConfig {
  // PANDA.md limits table.
  Vec7 q_min = (Vec7() << -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973).finished();
  Vec7 q_max = (Vec7() << 2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973).finished();
  Vec7 dq_max = (Vec7() << 2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61).finished();
  Vec7 ddq_max = (Vec7() << 15, 7.5, 10, 12.5, 15, 20, 20).finished();
  // Margins. Position: the range is shrunk by 0.05 rad (2.9 deg) at both ends, which covers the
  // joint-impedance tracking error of q behind q* (< 0.01 rad in the tests) with room to spare.
  // Velocity: 0.9 q̇_max, because the robot's safety locks at |q̇| > q̇_max on the *measured*
  // velocity, which overshoots q̇* by the tracking error. Acceleration: 1.0 (the robot checks no
  // acceleration in torque control; these are the paper's limits of eq:qp_constraints).
  double position_margin_rad = 0.05;
  double velocity_scale = 0.8;
  double acceleration_scale = 1.0;
  double return_rate_per_s = 10.0;  // outside the position box: return at this rate (1/s)
};

class JointLimits {
public:
  explicit JointLimits(const JointLimitsConfig& cfg);  // throws ConfigError

  // Box lb <= qdot <= ub for the next tick from the previous optimum (q_prev, dq_prev).
  // Returns true if the plain intersection of eq:qp_constraints was non-empty (false: one of the
  // recoveries above was used).
  bool compute(const Vec7& q_prev, const Vec7& dq_prev, double dt, Vec7& lb, Vec7& ub) const noexcept;
  // The position rows (braking and return rules) intersected with the velocity box for joint i at
  // q_prev, without the acceleration row. Returns false if a recovery rule was used.
  bool position_velocity_rows(int i, double q_prev, double dt, double& lo, double& hi) const noexcept;

  const JointLimitsConfig& config() const noexcept { return cfg_; }
  // The limits after margins and scales.
  const Vec7& q_lo() const noexcept { return q_lo_; }
  const Vec7& q_hi() const noexcept { return q_hi_; }
  const Vec7& dq_lim() const noexcept { return dq_lim_; }
  const Vec7& ddq_lim() const noexcept { return ddq_lim_; }

private:
  JointLimitsConfig cfg_;
  Vec7 q_lo_, q_hi_, dq_lim_, ddq_lim_;
};

}  // namespace imacatch::control
