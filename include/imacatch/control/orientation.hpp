#pragma once
// Orientation error for the CLIK task (eq:min_kyn_clik): the rotation vector of R_d R_a^T in the
// world frame, computed through the unit quaternion (quaternion log), so that
//   - it is exact for any angle (not the small-angle vee(R - R^T)/2 approximation), and
//   - it can be kept continuous through +-pi: OrientationError keeps the sign of the error
//     quaternion in the hemisphere of the previous tick's one, so the rotation vector grows
//     smoothly past pi (angle up to 2 pi) instead of flipping from +pi n to -pi n.
// The stateless rotation_log() returns the shortest rotation (angle in [0, pi]).
// Real-time: everything here is allocation-free and noexcept.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace imacatch::control {

// Rotation vector theta * n of a unit quaternion (theta = 2 atan2(|v|, w), so w < 0 gives
// theta > pi: the caller chooses the hemisphere). Stable near theta = 0 (series) and pi.
Eigen::Vector3d quaternion_log(const Eigen::Quaterniond& q) noexcept;

// Shortest-rotation vector of R (angle in [0, pi]).
Eigen::Vector3d rotation_log(const Eigen::Matrix3d& R) noexcept;

class OrientationError {
public:
  // Rotation vector of R_d R_a^T (world frame): the angular velocity that, applied for 1 s,
  // turns R_a into R_d. Continuous across ticks (see the file comment).
  const Eigen::Vector3d& update(const Eigen::Matrix3d& R_d, const Eigen::Matrix3d& R_a) noexcept;
  const Eigen::Vector3d& error() const noexcept { return e_; }
  // Forget the previous hemisphere: the next update() returns the shortest rotation.
  void reset() noexcept { have_prev_ = false; }

private:
  Eigen::Quaterniond prev_{1.0, 0.0, 0.0, 0.0};
  Eigen::Vector3d e_ = Eigen::Vector3d::Zero();
  bool have_prev_ = false;
};

}  // namespace imacatch::control
