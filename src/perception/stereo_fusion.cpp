#include "imacatch/error.hpp"
#include "imacatch/perception/stereo_fusion.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

namespace imacatch::perception {

Eigen::Vector3d camera_centre(const Eigen::Matrix<double, 3, 4>& P) noexcept {
  const Eigen::Matrix3d M = P.leftCols<3>();
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(M);
  if (!lu.isInvertible()) return Eigen::Vector3d::Constant(std::nan(""));
  return -lu.solve(P.col(3));
}

double ray_angle(const Eigen::Vector3d& centre_a, const Eigen::Vector3d& centre_b, const Eigen::Vector3d& p) noexcept {
  const Eigen::Vector3d ra = p - centre_a, rb = p - centre_b;
  const double c = ra.dot(rb) / (ra.norm() * rb.norm());
  return std::acos(std::clamp(c, -1.0, 1.0));
}

StereoFusion::StereoFusion(const PinholeCalibration& a, const PinholeCalibration& b, const StereoSettings& s)
    : cal_{a, b}, s_(s) {
  require(s.max_gap_s > 0.0 && s.max_gap_s <= 0.1, "StereoSettings.max_gap_s", "must be in (0, 0.1] s");
  require(s.max_reprojection_px > 0.0, "StereoSettings.max_reprojection_px", "must be > 0");
  require(s.min_ray_angle_rad > 0.0 && s.min_ray_angle_rad < M_PI / 2, "StereoSettings.min_ray_angle_rad",
          "must be in (0, pi/2)");
  for (int c = 0; c < 2; ++c) {
    centre_[static_cast<std::size_t>(c)] = camera_centre(cal_[static_cast<std::size_t>(c)].matrix());
    require(centre_[static_cast<std::size_t>(c)].allFinite(), c == 0 ? "camera a" : "camera b",
            "its projection has no finite centre (singular left 3x3)");
  }
  require((centre_[0] - centre_[1]).norm() > 1e-3, "cameras", "need distinct centres (baseline > 1 mm)");
}

bool StereoFusion::push(int cam, const PixelSample& d, StereoPoint& out) noexcept {
  if (cam != 0 && cam != 1) return false;
  Last& self = last_[static_cast<std::size_t>(cam)];
  Last& other = last_[static_cast<std::size_t>(1 - cam)];
  const auto gap_us = static_cast<std::int64_t>(std::llround(s_.max_gap_s * 1e6));
  const Last prev = self;
  self = Last{d, true, false};
  if (!other.valid || d.t_us - other.d.t_us > gap_us) {
    ++counts_.monocular;
    return false;
  }
  if (other.used) return false;
  const bool bracket = prev.valid && prev.d.t_us <= other.d.t_us && other.d.t_us <= d.t_us && d.t_us - prev.d.t_us <= gap_us;
  if (!bracket) {
    ++counts_.monocular;
    return false;
  }
  other.used = true;
  self.used = d.t_us == other.d.t_us;  // this detection is the point's instant: not again
  const double span = static_cast<double>(d.t_us - prev.d.t_us);
  const double w = span > 0.0 ? static_cast<double>(other.d.t_us - prev.d.t_us) / span : 1.0;
  const Eigen::Vector2d here((1.0 - w) * prev.d.u + w * d.u, (1.0 - w) * prev.d.v + w * d.v);
  const Eigen::Vector2d there(other.d.u, other.d.v);
  const Eigen::Vector2d& pa = cam == 0 ? here : there;
  const Eigen::Vector2d& pb = cam == 0 ? there : here;
  const Triangulation t = triangulate(cal_[0], pa, cal_[1], pb);
  const double angle = ray_angle(centre_[0], centre_[1], t.point);
  if (!t.point.allFinite() || !(t.reprojection_rms_px <= s_.max_reprojection_px) || !(angle >= s_.min_ray_angle_rad)) {
    ++counts_.rejected;
    return false;
  }
  out.t_us = other.d.t_us;
  out.p = t.point;
  out.reprojection_px = t.reprojection_rms_px;
  out.ray_angle_rad = angle;
  ++counts_.fused;
  return true;
}

}  // namespace imacatch::perception
