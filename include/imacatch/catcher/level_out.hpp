#pragma once
// The POC level-out of a tilted basket (issue 18): after a catch with the basket facing the ball,
// POC turns the basket back to horizontal with a cubic in the orientation coordinates phi -> 0
// (zero angular velocity at both ends: peak angular speed 1.5 |phi| / T, peak angular
// acceleration 6 |phi| / T^2). Its duration T is the shortest that respects
//  - the POC period Delta t_poc (the translation's cubic, sec:poc_online);
//  - the planner's orientation limits x_ang^max, xddot_ang^max (eq:plannerlimit);
//  - a share of the controller's joint box (velocity_scale dq_max, acceleration_scale ddq_max,
//    eq:qp_constraints) on every joint, for the joint rates r = J^+ [0; w_hat] that turn the
//    basket about the level-out axis w_hat = -phi / |phi| at 1 rad/s with the catching point held
//    (minimum-norm, J at the configuration of the switch).
// A level-out that takes the whole box leaves the CLIK nothing for the POC translation and the
// impact's disturbance; box-limited, the CLIK then fought the joint impedance until a
// joint-velocity or EE-speed reflex 0.5-0.8 s after the catch (throw-3d, README findings).
#include "imacatch/control/joint_limits.hpp"
#include "imacatch/control/robot_model.hpp"

#include <Eigen/Core>

namespace imacatch::catcher {

// The share of the joint box the level-out may take at its peak: the other half is for the POC
// translation, which starts at the catch velocity, and for the CLIK's corrections.
inline constexpr double kLevelOutBoxShare = 0.5;

struct LevelOutLimits {
  double t_min_s = 0.15;                   // Delta t_poc
  double w_max_radps = 2.5;                // x_ang^max (the smallest orientation axis's)
  double a_max_radps2 = 25.0;              // xddot_ang^max
  double box_share = kLevelOutBoxShare;
};

// T (s) for phi (rad, the orientation coordinates at the switch). |phi| ~ 0: t_min_s. A singular
// J (non-finite rates) falls back to the Cartesian terms. Real-time: no allocation, no throw.
double level_out_duration(const Eigen::Vector3d& phi, const control::Jacobian& J, const control::JointLimitsConfig& box,
                          const LevelOutLimits& lim) noexcept;

// The minimum-norm joint rates per rad/s of the level-out (J r = [0; -phi / |phi|]); zero for
// phi ~ 0.
control::Vec7 level_out_joint_rates(const Eigen::Vector3d& phi, const control::Jacobian& J) noexcept;

}  // namespace imacatch::catcher
