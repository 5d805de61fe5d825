#pragma once
// From the estimator's catch prediction to the planners' target.
#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "imacatch/estimation/catch_prediction.hpp"
#include "imacatch/planning/plan_types.hpp"

namespace imacatch::planning {

// The paper's target: the catching point x_o(t_c) and xdot_o(t_c); the basket held horizontal.
inline CatchTarget to_catch_target(const estimation::CatchPrediction& p) noexcept {
  return CatchTarget{p.t_c, p.position, p.velocity};
}

// The basket facing the ball (issue 18; the paper's future work, sec. multi-axis experiments):
// at t_c the basket normal is anti-parallel to the predicted incoming velocity, n = -xdot_o/|xdot_o|,
// or, if that tilts it more than max_tilt_rad from the vertical, the normal tilted max_tilt_rad
// towards n (the best reachable tilt). Orientation coordinates: the rotation vector phi of the
// minimal rotation taking +z to the normal, applied to the start orientation in the world frame
// (R_d = Exp(phi) R_start; the horizontal basket is phi = 0, as the planner's orientation axes
// assume). The catching point moves so that the ball's centre at t_c is one radius above the
// tilted basket along its normal: x_c = p_ball(t_c) - r n (on the horizontal basket this is the
// paper's x_o(t_c)), shifted in x-y by the capture offset of a crossing just outside the
// workspace (CatchConfig::capture_radius_m; zero otherwise). The linear axes still match xdot_o(t_c).
inline CatchTarget to_facing_catch_target(const estimation::CatchPrediction& p, double max_tilt_rad,
                                          double ball_radius_m) noexcept {
  CatchTarget t = to_catch_target(p);
  const double speed = p.velocity.norm();
  t.orientation.setZero();
  if (!(speed > 1e-6)) return t;
  const Eigen::Vector3d n_in = -p.velocity / speed;
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d k = z.cross(n_in);
  const double s = k.norm();
  if (s < 1e-12) return t;  // already vertical (a drop): horizontal basket
  const double tilt = std::min(std::atan2(s, z.dot(n_in)), max_tilt_rad);
  t.orientation = tilt * k / s;
  const Eigen::Vector3d n = Eigen::AngleAxisd(tilt, k / s) * z;
  t.position = p.ball_position - ball_radius_m * n;
  t.position.head<2>() += p.position.head<2>() - p.ball_position.head<2>();  // the capture offset
  return t;
}

// The basket normal that orientation coordinates phi give (Exp(phi) z).
inline Eigen::Vector3d basket_normal(const Eigen::Vector3d& phi) noexcept {
  const double a = phi.norm();
  if (a < 1e-12) return Eigen::Vector3d::UnitZ();
  return Eigen::AngleAxisd(a, phi / a) * Eigen::Vector3d::UnitZ();
}

}  // namespace imacatch::planning
