#include "imacatch/catcher/level_out.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

namespace imacatch::catcher {

control::Vec7 level_out_joint_rates(const Eigen::Vector3d& phi, const control::Jacobian& J) noexcept {
  const double angle = phi.norm();
  if (angle < 1e-9) return control::Vec7::Zero();
  control::Vec6 twist = control::Vec6::Zero();
  twist.tail<3>() = -phi / angle;
  const Eigen::Matrix<double, 6, 6> JJt = J * J.transpose();
  return J.transpose() * JJt.ldlt().solve(twist);
}

double level_out_duration(const Eigen::Vector3d& phi, const control::Jacobian& J, const control::JointLimitsConfig& box,
                          const LevelOutLimits& lim) noexcept {
  const double angle = phi.norm();
  double T = std::max({lim.t_min_s, 1.5 * angle / lim.w_max_radps, std::sqrt(6.0 * angle / lim.a_max_radps2)});
  if (angle < 1e-9) return T;
  const control::Vec7 r = level_out_joint_rates(phi, J);
  double per_v = 0.0, per_a = 0.0;  // max_i |r_i| / (share * limit_i)
  for (int i = 0; i < 7; ++i) {
    per_v = std::max(per_v, std::abs(r(i)) / (lim.box_share * box.velocity_scale * box.dq_max(i)));
    per_a = std::max(per_a, std::abs(r(i)) / (lim.box_share * box.acceleration_scale * box.ddq_max(i)));
  }
  const double T_joint = std::max(1.5 * angle * per_v, std::sqrt(6.0 * angle * per_a));
  if (std::isfinite(T_joint)) T = std::max(T, T_joint);
  return T;
}

}  // namespace imacatch::catcher
