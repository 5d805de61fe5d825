// Validation of the estimator configurations and the paper's filter instances.
#include "imacatch/error.hpp"
#include "imacatch/estimation/ballistic_kalman_filter.hpp"
#include "imacatch/estimation/catch_prediction.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace imacatch::estimation {
namespace {

bool pos(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

double chi2_gate_default(int dof) {
  switch (dof) {
    case 1: return 23.928;
    case 2: return 27.631;
    case 3: return 30.665;
    default: throw ConfigError("chi2_gate_default.dof", "must be 1..3");
  }
}

void KalmanConfig::validate() const {
  require(std::isfinite(accel_noise_psd) && accel_noise_psd >= 0.0, "KalmanConfig.accel_noise_psd",
          "must be finite and >= 0");
  require(pos(measurement_sigma_m), "KalmanConfig.measurement_sigma_m", "must be > 0");
  require(pos(initial_position_sigma_m), "KalmanConfig.initial_position_sigma_m", "must be > 0");
  require(pos(initial_velocity_sigma_mps), "KalmanConfig.initial_velocity_sigma_mps", "must be > 0");
  require(std::isfinite(gravity_mps2) && gravity_mps2 >= 0.0, "KalmanConfig.gravity_mps2",
          "must be finite and >= 0");
  require(std::isfinite(gate_chi2) && gate_chi2 >= 0.0, "KalmanConfig.gate_chi2",
          "must be >= 0 (0 = chi2_gate_default)");
  require(gate_after >= 0, "KalmanConfig.gate_after", "must be >= 0");
  require(max_consecutive_rejections >= 1, "KalmanConfig.max_consecutive_rejections", "must be >= 1");
}

void CatchConfig::validate() const {
  require(std::isfinite(catch_height_m), "CatchConfig.catch_height_m", "must be finite");
  require(std::isfinite(ball_radius_m) && ball_radius_m >= 0.0, "CatchConfig.ball_radius_m",
          "must be >= 0");
  require(min_measurements >= 1, "CatchConfig.min_measurements", "must be >= 1");
  require(pos(max_sigma_t_s), "CatchConfig.max_sigma_t_s", "must be > 0");
  require(pos(max_sigma_position_m), "CatchConfig.max_sigma_position_m", "must be > 0");
  require(pos(max_horizon_s), "CatchConfig.max_horizon_s", "must be > 0");
  require(workspace_min.allFinite() && workspace_max.allFinite() &&
              (workspace_min.array() <= workspace_max.array()).all(),
          "CatchConfig.workspace_min/workspace_max", "must be finite with min <= max");
  require(unobserved_position.allFinite(), "CatchConfig.unobserved_position", "must be finite");
  require(std::isfinite(surface_top_m), "CatchConfig.surface_top_m", "must be finite");
  require(std::isfinite(capture_radius_m) && capture_radius_m >= 0.0, "CatchConfig.capture_radius_m",
          "must be finite and >= 0");
  require(std::isfinite(reach_radius_m) && reach_radius_m >= 0.0, "CatchConfig.reach_radius_m",
          "must be finite and >= 0");
}

template <int N>
void BallisticKalmanFilter<N>::throw_axes() {
  throw ConfigError("BallisticKalmanFilter.axes", "distinct world axes in {0, 1, 2} expected");
}

template class BallisticKalmanFilter<1>;
template class BallisticKalmanFilter<2>;
template class BallisticKalmanFilter<3>;

KalmanFilter1D make_paper_filter_1d(const KalmanConfig& c) {
  return KalmanFilter1D(c, {2}, KalmanFilter1D::State(0.7, 0.0));
}
KalmanFilter2D make_paper_filter_2d(const KalmanConfig& c) {
  return KalmanFilter2D(c, {2, 1}, KalmanFilter2D::State(0.3, 1.0, -1.6, 2.5));
}
KalmanFilter3D make_filter_3d(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                              const KalmanConfig& c) {
  KalmanFilter3D::State x0;
  x0 << p0.x(), v0.x(), p0.y(), v0.y(), p0.z(), v0.z();
  return KalmanFilter3D(c, {0, 1, 2}, x0);
}

}  // namespace imacatch::estimation
