#include "imacatch/control/orientation.hpp"

#include <cmath>

namespace imacatch::control {

Eigen::Vector3d quaternion_log(const Eigen::Quaterniond& q_in) noexcept {
  Eigen::Quaterniond q = q_in;
  const double norm = q.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) return Eigen::Vector3d::Zero();
  q.coeffs() /= norm;
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  const double w = q.w();
  // theta = 2 atan2(s, w) in [0, 2 pi]; rotation vector = theta / s * v.
  if (s < 1e-8 && w > 0.0) {
    // theta / s = 2 / w (1 - s^2 / (3 w^2) + ...): exact to rounding for s < 1e-8.
    return (2.0 / w * (1.0 - s * s / (3.0 * w * w))) * v;
  }
  // s == 0 with w < 0 is the 2 pi rotation (identity reached the long way): its axis is undefined.
  if (s == 0.0) return Eigen::Vector3d::Zero();
  const double theta = 2.0 * std::atan2(s, w);
  return (theta / s) * v;
}

Eigen::Vector3d rotation_log(const Eigen::Matrix3d& R) noexcept {
  Eigen::Quaterniond q(R);
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return quaternion_log(q);
}

const Eigen::Vector3d& OrientationError::update(const Eigen::Matrix3d& R_d,
                                                const Eigen::Matrix3d& R_a) noexcept {
  Eigen::Quaterniond q(Eigen::Matrix3d(R_d * R_a.transpose()));
  q.normalize();
  if (have_prev_) {
    if (q.coeffs().dot(prev_.coeffs()) < 0.0) q.coeffs() = -q.coeffs();
  } else if (q.w() < 0.0) {
    q.coeffs() = -q.coeffs();
  }
  prev_ = q;
  have_prev_ = true;
  e_ = quaternion_log(q);
  return e_;
}

}  // namespace imacatch::control
