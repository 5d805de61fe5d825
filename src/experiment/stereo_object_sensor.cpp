#include "imacatch/error.hpp"
#include "imacatch/experiment/stereo_object_sensor.hpp"

#include <random>

namespace imacatch::experiment {

namespace {

EventSensorConfig pixel_mode(EventSensorConfig c) {
  c.pixel_output = true;
  return c;
}

}  // namespace

perception::PinholeCalibration fit_pinhole_calibration(const perception::PinholeCamera& cam, const Eigen::Vector3d& centre,
                                                       double half_extent_m, int pairs, double noise_px,
                                                       const Eigen::Vector3d& offset_m, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-half_extent_m, half_extent_m);
  std::normal_distribution<double> px(0.0, noise_px);
  std::vector<Eigen::Vector3d> world;
  std::vector<Eigen::Vector2d> pixels;
  for (int i = 0; i < pairs; ++i) {
    const Eigen::Vector3d w = centre + Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Vector2d p = cam.project(w);
    if (!p.allFinite() || p.x() < 0 || p.y() < 0 || p.x() >= cam.width || p.y() >= cam.height) continue;
    world.push_back(w + offset_m);  // a biased reference (e.g. a wrong TCP offset)
    pixels.emplace_back(p.x() + px(rng), p.y() + px(rng));
  }
  require(world.size() >= 6, "perception.calibration_pairs",
          "fewer than 6 calibration pairs fall inside a camera's image (a 3x4 projection needs 6)");
  return perception::PinholeCalibration::fit(world, pixels);
}

StereoEventObjectSensor::StereoEventObjectSensor(const StereoSensorConfig& c)
    : a_(pixel_mode(c.cameras[0])),
      b_(pixel_mode(c.cameras[1])),
      calib_{fit_pinhole_calibration(c.cameras[0].camera, c.calibration_centre, c.calibration_half_extent_m,
                                     c.calibration_pairs, c.calibration_noise_px, c.calibration_offset_m, c.seed ^ 0xa1ull),
             fit_pinhole_calibration(c.cameras[1].camera, c.calibration_centre, c.calibration_half_extent_m,
                                     c.calibration_pairs, c.calibration_noise_px, c.calibration_offset_m, c.seed ^ 0xb2ull)},
      fusion_(calib_[0], calib_[1], c.fusion) {
  pa_.reserve(4096);
  pb_.reserve(4096);
}

void StereoEventObjectSensor::step(double t, const Eigen::Vector3d& ball_true, std::vector<ObjectMeasurement>& out) noexcept {
  pa_.clear();
  pb_.clear();
  a_.step_pixels(t, ball_true, pa_);
  b_.step_pixels(t, ball_true, pb_);
  // The two cameras' detections of this millisecond, merged in time order (camera a first on ties).
  std::size_t i = 0, j = 0;
  perception::StereoPoint p;
  while (i < pa_.size() || j < pb_.size()) {
    const bool take_a = j >= pb_.size() || (i < pa_.size() && pa_[i].t_us <= pb_[j].t_us);
    const bool fused = take_a ? fusion_.push(0, pa_[i++], p) : fusion_.push(1, pb_[j++], p);
    if (fused) out.push_back({1e-6 * static_cast<double>(p.t_us), p.p});
  }
}

}  // namespace imacatch::experiment
