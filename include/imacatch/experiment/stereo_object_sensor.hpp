#pragma once
// Two simulated event cameras (issue 18): each its own camera model, EROS and PUCK
// (EventObjectSensor in pixel mode), each calibrated by the paper's least-squares procedure
// extended to 3-D (a 3x4 pinhole projection fitted on N noisy (pixel, world) pairs spread through
// the catching volume, calibration.hpp), fused into 3-D points by StereoFusion (pairing at the
// other camera's instants, triangulation, reprojection and ray-angle checks). A detection that
// the other camera cannot bracket gives no point (counted as monocular): one camera is a ray, and
// the 3-D estimator is never fed a guessed depth.
// step() allocates nothing after construction.
#include "imacatch/experiment/object_sensor.hpp"

#include <array>

namespace imacatch::experiment {

struct StereoSensorConfig {
  std::array<EventSensorConfig, 2> cameras;  // pixel_output is set by the sensor
  Eigen::Vector3d calibration_centre{0.45, -0.4, 0.7};
  double calibration_half_extent_m = 0.4;   // the pairs fill a cube of this half size
  int calibration_pairs = 30;
  double calibration_noise_px = 0.5;
  Eigen::Vector3d calibration_offset_m = Eigen::Vector3d::Zero();
  perception::StereoSettings fusion;
  std::uint64_t seed = 1;
};

class StereoEventObjectSensor {
public:
  explicit StereoEventObjectSensor(const StereoSensorConfig& c);  // throws ConfigError
  void step(double t, const Eigen::Vector3d& ball_true, std::vector<ObjectMeasurement>& out) noexcept;

  std::uint64_t events() const noexcept { return a_.events() + b_.events(); }
  const perception::StereoCounts& counts() const noexcept { return fusion_.counts(); }
  std::uint64_t detections(int cam) const noexcept { return cam == 0 ? a_.tracks() : b_.tracks(); }
  const perception::FitReport& calibration_report(int cam) const noexcept {
    return cam == 0 ? calib_[0].report() : calib_[1].report();
  }

private:
  EventObjectSensor a_, b_;
  std::array<perception::PinholeCalibration, 2> calib_;
  perception::StereoFusion fusion_;
  std::vector<perception::PixelSample> pa_, pb_;
};

// The 3x4 projection of `cam` fitted on `pairs` noisy pairs in the cube around `centre`.
perception::PinholeCalibration fit_pinhole_calibration(const perception::PinholeCamera& cam, const Eigen::Vector3d& centre,
                                                       double half_extent_m, int pairs, double noise_px,
                                                       const Eigen::Vector3d& offset_m, std::uint64_t seed);

}  // namespace imacatch::experiment
