#pragma once
// Catch prediction from the Kalman estimate: the time t_c at which the ball's centre, descending,
// crosses the catching plane (catching height + ball radius: the basket's catching point is at
// catch_height_m when its surface touches the ball's bottom), and the object's state there,
// x_o(t_c), xdot_o(t_c), with their uncertainty.
//
// Uncertainty: the covariance is propagated to the predicted crossing time tau,
// P(tau) = F P F' + Q(tau), then mapped to the plane: a height error dz at tau shifts the crossing
// time by dt_c = dz / s (s = |pdot_z(tau)|, the descending speed), so
//   sigma_tc^2 = P_zz(tau) / s^2,   Cov[x_c] = J P(tau) J',  J = I + xdot(tau) e_z' / s
// (first order; J removes the z position variance, which the plane fixes).
#include "imacatch/estimation/ballistic_kalman_filter.hpp"

#include <Eigen/Core>

#include <string_view>

namespace imacatch::estimation {

enum class CatchStatus {
  ok,
  not_converged,         // too few measurements, or sigma(t_c) / sigma(position) too large
  never_reaches_height,  // apex below the catching plane, already past it, or beyond max_horizon_s
  outside_workspace,     // crosses the plane outside [workspace_min, workspace_max] (x, y)
  no_estimate,           // the filter has had no measurement yet
};

constexpr std::string_view to_string(CatchStatus s) noexcept {
  switch (s) {
    case CatchStatus::ok: return "ok";
    case CatchStatus::not_converged: return "not_converged";
    case CatchStatus::never_reaches_height: return "never_reaches_height";
    case CatchStatus::outside_workspace: return "outside_workspace";
    case CatchStatus::no_estimate: return "no_estimate";
  }
  return "unknown";
}

struct CatchConfig {
  double catch_height_m = 0.35;  // paper sec:exp1D: basket catching point height at the catch
  double ball_radius_m = 0.031;  // 62 mm ball: its centre crosses catch_height + radius
  int min_measurements = 10;     // 20 ms of a 500 Hz track
  double max_sigma_t_s = 0.01;   // converged when sigma(t_c) <= 10 ms (one planner sample)
  double max_sigma_position_m = 0.02;  // and sigma of the catching point <= 2 cm (each axis)
  double max_horizon_s = 2.0;    // longer predictions are treated as never reaching
  // Reachable catching region (x, y used; z is the plane). Default: around the basket start.
  Eigen::Vector3d workspace_min{0.2, -0.7, 0.2};
  Eigen::Vector3d workspace_max{0.8, 0.7, 0.9};
  // The catching surface (issue 18): the workspace box's x-y section at heights from
  // catch_height_m up to surface_top_m. When the ball's descending path crosses the catching plane
  // outside the box, the catch is the lowest point of that path (the latest time: the most time to
  // get there) inside the box and not above surface_top_m; it must be on the descending branch.
  // surface_top_m <= catch_height_m: off (the paper's fixed plane; outside_workspace).
  double surface_top_m = 0.0;
  // The capture radius (issue 18): the basket is a plate, not a point. A plane (or surface)
  // crossing outside the box by at most capture_radius_m in x-y is still caught: the catching
  // point is the box's nearest point, and the ball lands that far off the basket's centre.
  // 0 (default, the paper): such a crossing is outside_workspace. The scenario's default is the
  // basket's half size minus two ball radii (experiment::Scenario::catch_capture_radius_m).
  double capture_radius_m = 0.0;
  // The reach (issue 18): catching points no farther than reach_radius_m (x-y) from the base's z
  // axis; a crossing beyond it is caught there (pulled radially in), within the capture radius.
  // Where the arm, stretched out, cannot brake and level the basket out inside its joint box
  // (sim::reach_radius, `imacatch pose-capacity --reach`). 0 (default): no limit beyond the box.
  double reach_radius_m = 0.0;
  // World coordinates of axes the filter does not estimate (1-D: x, y of the drop), at rest.
  Eigen::Vector3d unobserved_position{0.45, 0.0, 0.0};

  void validate() const;  // throws ConfigError("CatchConfig.<field>: ...")
};

struct CatchPrediction {
  CatchStatus status = CatchStatus::no_estimate;
  double t_c = 0.0;             // absolute time of the catch [s]
  double time_to_catch = 0.0;   // t_c - t_now
  double sigma_t_c = 0.0;       // [s]
  Eigen::Vector3d ball_position = Eigen::Vector3d::Zero();  // ball centre at t_c
  Eigen::Vector3d position = Eigen::Vector3d::Zero();       // catching point: x_o(t_c) (basket)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();       // xdot_o(t_c)
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();  // [x_o; xdot_o]
  int measurements = 0;
  bool raised = false;          // caught on the catching surface above catch_height_m
  double capture_offset_m = 0.0;  // > 0: the box's nearest point, this far (x-y) from the ball's crossing
  bool usable() const noexcept { return status == CatchStatus::ok; }
};

// No allocation, no throw. t_now: the caller's clock (for time_to_catch). The config is assumed
// validated (CatchPredictor does it).
template <int N>
CatchPrediction predict_catch(const BallisticKalmanFilter<N>& kf, double t_now,
                              const CatchConfig& c) noexcept;

// Owns a validated CatchConfig; the catching height may be changed (catch_height: auto).
class CatchPredictor {
public:
  explicit CatchPredictor(const CatchConfig& c = {}) : c_(c) { c_.validate(); }
  template <int N>
  CatchPrediction predict(const BallisticKalmanFilter<N>& kf, double t_now) const noexcept {
    return predict_catch(kf, t_now, c_);
  }
  void set_catch_height(double h) noexcept { c_.catch_height_m = h; }
  const CatchConfig& config() const noexcept { return c_; }

private:
  CatchConfig c_;
};

}  // namespace imacatch::estimation
