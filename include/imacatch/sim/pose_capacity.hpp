#pragma once
// Cartesian speed and acceleration capacity of a pose (issue 13): how fast the catching point can
// move along a direction d with its orientation held, under joint boxes. Exact LP:
//
//   max s  s.t.  J(q) qdot = s [d; 0],  |qdot_i| <= b_i                          (speed)
//   max a  s.t.  J(q) qddot = a [d; 0], |qddot_i| <= c_i, |M qddot + g|_i <= tau_max_i  (from rest)
//
// J is 6x7 with a one-dimensional null space n at a regular pose, so every solution is
// qdot = s p + alpha n (p = J^+ [d; 0]): a two-variable LP in (s, alpha), solved exactly by
// enumerating the vertices of its feasible polygon (pairs of active constraints).
// Offline (tools, the pose-capacity command): allocates.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "imacatch/control/joint_limits.hpp"
#include "imacatch/control/robot_model.hpp"

namespace imacatch::sim {

// A row of the (s, alpha) LP: c_s s + c_a alpha <= h.
struct Lp2Row {
  double c_s = 0.0, c_a = 0.0, h = 0.0;
};

struct Lp2Result {
  bool feasible = false;
  bool bounded = true;
  double s = 0.0, alpha = 0.0;
};

// max s subject to rows; vertex enumeration (exact up to rounding).
Lp2Result maximize_s(const std::vector<Lp2Row>& rows);

struct DirectionalCapacity {
  double value = 0.0;          // m/s (speed) or m/s^2 (acceleration)
  control::Vec7 joint = control::Vec7::Zero();  // the joint velocities / accelerations achieving it
  int binding_joint = -1;      // 1-based joint whose bound is active (largest |x_i| / bound_i)
  bool singular = false;       // J lost rank: the direction cannot be followed with s != 0
};

// max s: J qdot = s [d; 0], |qdot_i| <= bound_i. d need not be normalised (it is).
DirectionalCapacity speed_capacity(const control::Jacobian& J, const Eigen::Vector3d& d, const control::Vec7& bound);
// From rest: max a: J qddot = a [d; 0], |qddot_i| <= ddq_bound_i, |M qddot + g|_i <= tau_max_i.
DirectionalCapacity acceleration_capacity(const control::Jacobian& J, const control::Mat7& M, const control::Vec7& g,
                                          const Eigen::Vector3d& d, const control::Vec7& ddq_bound,
                                          const control::Vec7& tau_max);

struct CapacityLimits {
  control::Vec7 q_min, q_max, dq_max, ddq_max, tau_max;
  double velocity_scale = 0.8;  // the controller's own box (control::JointLimitsConfig)
};
// PANDA.md limits (the same as control::JointLimitsConfig and sim::SafetyConfig).
CapacityLimits panda_limits();

struct PoseCapacity {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // basket normal (catching frame z)
  std::vector<Eigen::Vector3d> directions;           // as asked (normalised)
  std::vector<DirectionalCapacity> speed_full, speed_box, accel;  // per direction
  double limit_margin_rad = 0.0;  // min_i distance of q_i to its range ends
  int limit_margin_joint = -1;    // 1-based
  double manipulability = 0.0;    // sqrt(det(J J^T))
};

PoseCapacity pose_capacity(control::RobotModel& model, const control::Vec7& q, const std::vector<Eigen::Vector3d>& directions,
                           const CapacityLimits& limits);

// Pose with the catching point at `target` and the basket normal along world +z (yaw free),
// from `seed`, by damped least squares with a null-space pull towards `seed`; then pure
// Gauss-Newton. Returns false if it does not converge to 1e-9 inside the joint ranges.
bool solve_basket_pose(control::RobotModel& model, const CapacityLimits& limits, const Eigen::Vector3d& target,
                       control::Vec7& q);

// The reach of the catching point along an azimuth (issue 18): walking it radially out from
// r_start_m at every height of `heights` (basket horizontal), each pose by continuation from the
// last one (the first from `seed`), the largest radial distance r from the base's z axis at which
// every height's pose exists with every joint i at least required[k](i) from its range ends
// (steps of step_m, then bisection to tol_m). Beyond it the stretched arm cannot brake the catch
// and level the basket out inside its joint box (reach_margins: the criterion).
struct ReachResult {
  bool found = false;        // the pose at r_start_m already fails: false
  double radius_m = 0.0;
  std::vector<control::Vec7> q;  // per height, at radius_m
  double slack_rad = 0.0;    // min over heights and joints of (distance to the range end - required)
  int binding_joint = -1;    // 1-based, the joint failing just beyond radius_m (-1: no pose there)
  int binding_height = -1;   // its index in heights
};
struct ReachQuery {
  double azimuth_rad = 0.0;
  std::vector<double> heights;
  std::vector<control::Vec7> required;  // per height: joint-limit margin required [rad]
  double r_start_m = 0.35, r_end_m = 1.2, step_m = 0.01, tol_m = 5e-4;
};
// The criterion's margins: at the catch every joint can still stop from the controller's
// velocity box before the controller's position box, position_margin + (velocity_scale
// dq_max)^2 / (2 acceleration_scale ddq_max) (joint 2: 0.05 + 0.202 rad); at the POC end, where
// the arm has stopped, the position box's margin alone.
void reach_margins(const control::JointLimitsConfig& box, control::Vec7& at_catch, control::Vec7& at_rest);
ReachResult reach_radius(control::RobotModel& model, const CapacityLimits& limits, const control::Vec7& seed,
                         const ReachQuery& query);

}  // namespace imacatch::sim
