#pragma once
// Two event cameras, one 3-D point (issue 18): each camera's tracker gives time-stamped pixel
// detections of the ball at its own instants (PUCK reports when its surface says so, not on a
// common clock), and a point in space needs both rays at the same instant. StereoFusion pairs
// them:
//
//   1. when a detection of one camera arrives, the other camera's latest detection (at t_o) is
//      bracketed by this camera's previous and new detections, no more than max_gap_s apart:
//      this camera's pixel is linearly interpolated to t_o (the ball moves 2.5 mm per ms at
//      2.5 m/s, so the tracker's ~1 ms updates are interpolated, not extrapolated). The point
//      is stamped t_o and emitted one update of this camera later; each detection is used once,
//      so the points come in time order;
//   2. the pixel pair is triangulated (calibration.hpp: DLT + Gauss-Newton on the reprojection);
//   3. the point is kept only if its reprojection error is at most max_reprojection_px and the
//      two rays meet at an angle of at least min_ray_angle_rad (near-parallel rays put the point
//      anywhere along their common direction: the depth error grows as 1 / sin(angle)).
//
// A detection while the other camera has nothing within max_gap_s (it lost the ball, or has not
// acquired it yet), or whose own previous detection is too old to bracket, is counted as
// monocular and gives no point: one ray is a line, not a position, and the
// fusion does not guess the depth. Each output point carries its depth-error scale,
// pixel noise x baseline geometry, for a measurement covariance.
//
// Real time: the last detection per camera is all it keeps; nothing is allocated.
#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "imacatch/perception/calibration.hpp"

namespace imacatch::perception {

struct PixelSample {
  std::int64_t t_us = 0;
  double u = 0.0, v = 0.0;
};

struct StereoSettings {
  double max_gap_s = 0.004;            // widest bracket interpolated (tracker updates: ~1 ms)
  double max_reprojection_px = 3.0;    // larger: the two detections are not the same point
  double min_ray_angle_rad = 0.1745;   // 10 degrees
};

struct StereoPoint {
  std::int64_t t_us = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  double reprojection_px = 0.0;
  double ray_angle_rad = 0.0;
};

struct StereoCounts {
  std::uint64_t fused = 0;
  std::uint64_t monocular = 0;   // no bracket in the other camera: no point
  std::uint64_t rejected = 0;    // bracketed, but reprojection or ray angle failed
};

class StereoFusion {
public:
  // a, b: the two cameras' 3x4 projections (fitted from point pairs); their centres must differ.
  StereoFusion(const PinholeCalibration& a, const PinholeCalibration& b, const StereoSettings& s = {});

  // A detection of camera `cam` (0 or 1); detections arrive in time order over both cameras.
  // Returns true and fills `out` when it closed a bracket around the other camera's latest
  // detection and the triangulated point passed both checks.
  bool push(int cam, const PixelSample& d, StereoPoint& out) noexcept;

  const StereoCounts& counts() const noexcept { return counts_; }
  // Camera centre in world coordinates (null space of the projection).
  const Eigen::Vector3d& centre(int cam) const noexcept { return centre_[static_cast<std::size_t>(cam)]; }

private:
  struct Last {
    PixelSample d;
    bool valid = false, used = false;
  };
  std::array<PinholeCalibration, 2> cal_;
  std::array<Eigen::Vector3d, 2> centre_;
  StereoSettings s_;
  std::array<Last, 2> last_{};
  StereoCounts counts_;
};

// The angle between the rays from two camera centres to a point (radians).
double ray_angle(const Eigen::Vector3d& centre_a, const Eigen::Vector3d& centre_b, const Eigen::Vector3d& p) noexcept;

// Camera centre of a 3x4 projection P = [M | m]: C = -M^-1 m (NaN if M is singular).
Eigen::Vector3d camera_centre(const Eigen::Matrix<double, 3, 4>& P) noexcept;

}  // namespace imacatch::perception
