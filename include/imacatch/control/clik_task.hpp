#pragma once
// Closed-loop inverse kinematics task (eq:min_kyn_clik), the first level of the HQP:
//
//   min_qdot || J qdot - ( K_v (xdot_d - xdot_a) + K_p (x_d - x_a) ) ||^2
//
// J is the 6x7 catching-point Jacobian [linear; angular] in the world frame; x_d - x_a is the
// 6-D pose error: position difference and the rotation vector of R_d R_a^T (orientation.hpp,
// continuous through +-pi); x_a and xdot_a are the *measured* pose and twist (the paper's
// "actual" trajectory: closing the loop on the measurement is what makes K_p a physical
// stiffness-like gain, see stiffness_policy.hpp). K_p, K_v diagonal, given per tick.
//
// Optional velocity feed-forward (not in the paper, default 0): rhs += f * xdot_d. With f = 0 the
// law tracks a ramp with the lag xdot_d / K_p (22 mm at 1 m/s for K_p = 45); f = 1 removes it.
//
// Optional speed caps (ours, default off): the linear and the angular part of the rhs are each
// scaled down, direction kept, to at most linear_speed_max (m/s) and angular_speed_max (rad/s).
// Why: the rhs is the EE twist the level asks for, and Franka's reflex stops the robot when the
// measured EE speed exceeds 1.7 m/s or 2.5 rad/s (PANDA.md). A lagging arm (a joint at its box)
// makes K_p (x_d - x_a) grow, and the catch-up twist crossed 2.5 rad/s on tilted 3-D catches
// (README "3-D catching"). Inside the caps the law is unchanged.
#include <limits>

#include <Eigen/Core>

#include "imacatch/control/cartesian_reference.hpp"
#include "imacatch/control/orientation.hpp"
#include "imacatch/control/robot_model.hpp"

namespace imacatch::control {

class ClikTask {
public:
  static constexpr double kNoCap = std::numeric_limits<double>::infinity();
  // Throws ConfigError if the feed-forward is not finite or a cap is not > 0.
  explicit ClikTask(double velocity_feedforward = 0.0, double linear_speed_max = kNoCap,
                    double angular_speed_max = kNoCap);

  // Fills A (6x7) = J and b (6) = the CLIK rhs from a model updated at the measured (q, dq).
  // Real-time: no allocation, no throw.
  void fill_level(const RobotModel& model, const CartesianReference& ref, Eigen::Ref<Eigen::MatrixXd> A,
                  Eigen::Ref<Eigen::VectorXd> b) noexcept;

  // x_d - x_a of the last fill_level (position m, rotation vector rad).
  const Vec6& pose_error() const noexcept { return error_; }
  const Vec6& rhs() const noexcept { return rhs_; }
  // Whether the last fill_level scaled the rhs down to a speed cap.
  bool speed_capped() const noexcept { return capped_; }
  void reset() noexcept { orientation_.reset(); }

private:
  double feedforward_, linear_max_, angular_max_;
  bool capped_ = false;
  OrientationError orientation_;
  Vec6 error_ = Vec6::Zero(), rhs_ = Vec6::Zero();
};

}  // namespace imacatch::control
