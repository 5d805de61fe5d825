#pragma once
// A scenario: everything that defines one catching experiment (configs/*.yaml). Loaded and
// validated at the boundary; the blocks receive plain values.
#include "imacatch/error.hpp"
#include "imacatch/control/dim_task.hpp"
#include "imacatch/experiment/thrower.hpp"
#include <Eigen/Core>

#include <cstdint>
#include <algorithm>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace imacatch::experiment {

struct BallScenario {
  double mass_kg = 0.1;        // paper: 3D-printed hard-plastic ball, 0.1 kg
  double radius_m = 0.031;     // Ø 62 mm
  // Identified (imacatch identify, docs/lab-identification.md): e = 0.28 from the paper's
  // F_max/BTI/DRI rows (loss within 10 % of its minimum over 0.25-0.30). sim::kDefaultRestitution
  // (0.6) is the bare testbed's.
  double restitution = 0.28;
  bool release_over_basket = true;  // x, y of the release taken from the basket's start position
  Eigen::Vector3d release_position_m{0.0, 0.0, 0.67};  // x, y ignored when release_over_basket
  Eigen::Vector3d release_velocity_mps = Eigen::Vector3d::Zero();
  double release_time_s = 0.1;  // the ball is held still until then
  // Randomised release (sweeps, throws): uniform in [-r, +r] per component around the release
  // state, drawn from the scenario's seed. Zero = deterministic release.
  Eigen::Vector3d randomize_position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d randomize_velocity_mps = Eigen::Vector3d::Zero();
  // ball.throw: an aimed throw drawn per seed (thrower.hpp); replaces the release state above.
  ThrowerScenario thrower;
};

// How the pipeline sees the ball.
struct PerceptionScenario {
  std::string mode = "events";   // events: camera model -> EROS -> PUCK -> calibration; direct: noisy positions
  double rate_hz = 500.0;        // direct: measurement rate (paper: tracker output > 500 Hz)
  double noise_m = 0.002;        // direct: white noise per coordinate
  double latency_s = 0.0;        // added transport latency of every measurement
  double dropout = 0.0;          // probability that a measurement is lost
  Eigen::Vector3d calibration_offset_m = Eigen::Vector3d::Zero();  // systematic error of the world map
  std::string camera = "drop_cam";  // events: the MJCF camera that defines the pinhole model
  double event_noise_rate_hz = 0.1;  // events: background activity per pixel
  // events: what the camera model renders: full = the MuJoCo scene (robot links, basket, ball,
  // floor); ball = the ball alone on a uniform background (cheaper, the robot makes no events).
  std::string event_scene = "full";
  int event_hot_pixels = 0;              // events: pixels firing regardless of the scene
  double event_hot_pixel_rate_hz = 50.0;  // events: each hot pixel's Poisson rate
  int calibration_pairs = 30;        // events: (pixel, world) pairs of the least-squares map (paper: 30)
  double calibration_noise_px = 0.5;
  // events: 1 = the paper's camera (perception.camera, a plane calibration in the ball's plane);
  // 2 = two pinhole event cameras looking at stereo_target_m, each with its own EROS + PUCK,
  // calibrated in 3-D and fused by triangulation (issue 18). A 3-D filter with events needs 2.
  int cameras = 1;
  Eigen::Vector3d stereo_a_position_m{2.3, -0.6, 0.7};  // in front of the robot, facing -x
  Eigen::Vector3d stereo_b_position_m{1.4, -2.6, 0.8};  // upstream of the throws: rays meet at ~64 deg
  Eigen::Vector3d stereo_target_m{0.45, -0.6, 0.6};     // both optical axes; calibration cube centre
  // Half size of the calibration cube around stereo_target_m in which the (pixel, world) pairs are
  // drawn (pairs outside a camera's image are dropped). It should hold the flight: outside it
  // the fitted 3x4 projections extrapolate.
  double stereo_calibration_half_extent_m = 0.4;
  double stereo_focal_px = 600.0;
  int stereo_width_px = 640, stereo_height_px = 480;
};

struct EstimatorScenario {
  std::string filter = "auto";          // auto | 1d | 2d | 3d (auto: from the release velocity)
  double accel_noise_psd = 1e-3;        // KalmanConfig::accel_noise_psd
  double measurement_sigma_m = 0.002;   // KalmanConfig::measurement_sigma_m
  // Initial guess; empty: the paper's (1-D [0.7, 0]; 2-D [p_z, pdot_z, p_y, pdot_y] = [0.3, 1, -1.6, 2.5]).
  std::optional<Eigen::Vector3d> initial_position_m, initial_velocity_mps;
};

struct ForceSensorScenario {
  double noise_force_N = 0.0;
  double noise_torque_Nm = 0.0;
  double bandwidth_hz = 0.0;  // 0: no low-pass
  double delay_s = 0.0;       // transport delay of the reading to the pipeline (fault option)
};

// The lab's unpublished parameters (issue 13), scenario keys under `testbed:`. Every default
// names its source: a published number, "model" (the project's MJCF/testbed as built), or
// "identified" (fitted by `imacatch identify` to the paper's training rows,
// docs/lab-identification.md). `--set testbed.<key>=...` changes one for a run.
struct TestbedScenario {
  // Ball/basket contact: stiffness per unit mass (N/m per kg, MuJoCo direct solref). It is the
  // lumped series compliance between the ball's centre and the basket body: ball shell, the
  // printed plate's bending about its central mount, and the plate/lining contact. Identified.
  double contact_stiffness_per_s2 = 7000.0;  // identified (loss within 3 % over 5000-8500)
  // F/T sensor's anti-alias low-pass before the 1 kHz sampling (physics rate): order 0/1/2,
  // cutoff, damping ratio. Identified (cutoff: `imacatch identify` over 15/20/25/30/40 Hz with
  // the FP rows standing at the catch height, minimum at 25 Hz, docs/lab-identification.md §3);
  // order 2 with Butterworth damping is a design choice (a common anti-alias filter).
  int ft_filter_order = 2;
  double ft_filter_hz = 25.0;
  double ft_filter_damping = 0.70710678118654752;
  // Momentum-observer gain of tau_ext_hat (1/s). Franka publishes no filter: assumption 100 1/s
  // (time constant 10 ms); its 50..200 1/s range is swept by `imacatch identify --sensitivity`.
  double observer_gain_per_s = 100.0;
  // Upper collision thresholds, "acceleration" set: libfranka examples {20 N m per joint},
  // {20 N, 20 N m} at the EE (PANDA.md). "Nominal" set: libfranka examples 10 / 10 (PANDA.md).
  double reflex_force_N = 20.0;
  double reflex_torque_Nm = 20.0;
  double reflex_force_nominal_N = 10.0;
  double reflex_torque_nominal_Nm = 10.0;
  // Which set applies: acceleration (always; the phase rule is not published, so the testbed
  // keeps the set the libfranka examples name for motion), nominal, or motion (acceleration set
  // while max |q̈_i| > reflex_motion_accel_radps2). Assumption.
  std::string reflex_threshold_rule = "acceleration";
  double reflex_motion_accel_radps2 = 1.0;
  // Link-side torque sensor range (N m, 0 = unlimited): not published, unlimited (assumption).
  double torque_sensor_range_Nm = 0.0;
  // Joint velocity limits the robot locks at: soft = libfranka kSoftMaxJointVelocity
  // (2.175/2.61 rad/s, PANDA.md), max = libfranka 0.9 kMaxJointVelocity (+10 %).
  std::string joint_velocity_limits = "soft";
  // Basket: plate half side, rim height, rolling resistance (MuJoCo rolling friction, m).
  // Argued, not fitted (docs/lab-identification.md "Basket"): the paper gives no size, but its
  // throws met the basket 7.7-13 cm from the planned point (sec:exp3D) and were caught, so the
  // plate's half side must exceed 13 cm + the ball's 3.1 cm radius margin -> 0.15 m (the model
  // file's 0.16 m plate could not have held them); a rim of about the ball's radius (3 cm)
  // returns a rolling ball where a 1 cm rim launches it; rolling resistance mu_r = 1.5 mm
  // (c_rr = mu_r / r = 0.05, the upper end for a printed or lined plate) stops a ball rolling at
  // the throws' 0.1-0.3 m/s residual speed within the basket.
  double basket_half_size_m = 0.15;
  double basket_rim_height_m = 0.03;
  double rolling_resistance_m = 0.0015;
};

struct PostCatchScenario {
  double t_poc_s = 0.2;   // Δt_poc
  double d_lim_m = 0.13;  // d_lim
  double force_threshold_N = 3.0;  // F_th
  std::string stiffness_model;     // VIC: learned model file (empty: models/stiffness_gmr.json)
  double after_tc_s = 0.0;         // POC also starts this long after the estimated t_c without contact
};

struct Scenario {
  std::string name;
  std::string source_file;
  std::string method = "HOLD";
  double duration_s = 1.5;
  std::uint64_t seed = 1;
  double catch_height_m = 0.35;
  bool catch_height_auto = false;   // catch.height_m: auto (first stage eq:general_QP_formulation_old)
  // catch.surface_top_m: the catching surface's top (estimation::CatchConfig::surface_top_m); a
  // throw crossing the catching plane outside the planner's x-y box is caught higher up its path,
  // where it is inside the box. 0 (default, the paper): off.
  double catch_surface_top_m = 0.0;
  // catch.capture_radius_m (estimation::CatchConfig::capture_radius_m): a crossing at most this far
  // (x-y) outside the planner's box is caught by the box's nearest point, off the basket's centre.
  // Unset: testbed.basket_half_size_m - 2 ball.radius_m (0.088 m), so that the ball's centre lands
  // at least one ball diameter inside the plate's edge (0 for a plate under two radii). 0: the
  // paper's fixed box.
  std::optional<double> catch_capture_radius_m;
  // catch.reach_radius_m (estimation::CatchConfig::reach_radius_m): catching points at most this
  // far (x-y) from the base's z axis; 0 (default): off. throw-3d.yaml's value is the one
  // `imacatch pose-capacity configs/throw-3d.yaml --reach` prints.
  double catch_reach_radius_m = 0.0;
  double capture_radius() const {
    return catch_capture_radius_m ? *catch_capture_radius_m : std::max(0.0, testbed.basket_half_size_m - 2.0 * ball.radius_m);
  }
  std::string interpolation = "linear";  // planner.interpolation: linear | euler
  // controller.velocity_feedforward: CLIK rhs += f xdot_d (not in eq:min_kyn_clik, which lags a
  // moving reference by xdot_d / K_p: 22 mm at 1 m/s with K_H = 45).
  double velocity_feedforward = 0.0;
  // controller.redundancy_gain: the -DIM/-RMM level's null-space gradient gain (rad^2/s,
  // control::DimTaskConfig::gain; 0 = the paper's pure row, bang-bang).
  double redundancy_gain = control::DimTaskConfig{}.gain;
  // controller.dim_inverse: the pseudo-inverse of eq:dm_index for -DIM (control::DimInverse:
  // dynamic | momentum | kinematic; README "DIM: three readings of J^+").
  std::string dim_inverse = control::to_string(control::DimTaskConfig{}.inverse);
  // controller.cartesian_speed_fraction: the share of Franka's EE speed reflex limits (1.7 m/s,
  // 2.5 rad/s, PANDA.md) that the CLIK twist and the plan's per-axis box corner may use (ours).
  // 0.9 keeps a commanded speed 10 % from the reflex (the project's knife-edge band); 1-D and
  // 2-D plans (corner 1 and 1.41 m/s) are below it and unchanged.
  double cartesian_speed_fraction = 0.9;
  // planner.orient_basket: the basket normal against the predicted incoming velocity at t_c
  // (issue 18), tilted at most planner.max_tilt_deg; false: horizontal (the paper).
  bool orient_basket = false;
  double max_tilt_deg = 45.0;
  // planner.angular_speed_max_rps: the orientation axes' speed limit (paper eq:plannerlimit: 2.5,
  // which is also Franka's EE angular-speed reflex: a plan at it trips the reflex on any overshoot).
  double angular_speed_max_rps = 2.5;
  std::string fp_profile = "step";  // planner.fp_profile: step (the paper's FP) | time_optimal
  // planner.fp_start: where an FP method's basket starts. catch_height (default): straight below
  // its start pose, at catch.height_m, standing there before the release (the paper's FP VME,
  // 2.48-2.54 m/s, is the ball's free-fall speed at the catch height: the basket stood there; from
  // 0.12 m above it could not have, README "FP starts at the catch height"); start_pose: at
  // robot.q0_rad like the VM methods, moving to the catch point after the first estimate.
  std::string fp_start = "catch_height";
  std::optional<Eigen::Matrix<double, 7, 1>> q0_rad;  // default: the testbed's catching pose
  BallScenario ball;
  ForceSensorScenario ft_sensor;
  PostCatchScenario poc;
  PerceptionScenario perception;
  EstimatorScenario estimator;
  TestbedScenario testbed;
  bool safety_enabled = true;
};

// Limits of scenario values that command-line flags share (same range as the YAML key).
inline constexpr std::int64_t kMaxSeed = 1'000'000'000'000;  // seed: 0 .. kMaxSeed
struct KeyRange {
  double lo, hi;
};
inline constexpr KeyRange kCatchHeightRange{0.0, 2.0};         // catch.height_m
inline constexpr KeyRange kRateHzRange{1.0, 1000.0};           // perception.rate_hz
inline constexpr KeyRange kNoiseRange{0.0, 0.5};               // perception.noise_m
inline constexpr KeyRange kTPocRange{0.01, 5.0};               // poc.t_poc_s
inline constexpr KeyRange kForceThresholdRange{0.01, 1000.0};  // poc.force_threshold_N

// The method names of the paper (PRC-POC[-DIM]) plus HOLD (robot holds its start pose).
const std::vector<std::string>& known_methods();
bool is_known_method(const std::string& method);

// key=value overrides (dotted keys, YAML values), applied before validation.
using Overrides = std::vector<std::pair<std::string, std::string>>;
Overrides parse_overrides(const std::vector<std::string>& assignments);

// Reads and validates a scenario file; throws ConfigError (a bad value: "file:line: field: why") or FileError (cannot read, YAML syntax) naming the file and field (a value
// set by an override is named by its --set argument). Refuses a path that is not a regular file,
// and a file without keys (empty or comments only). Duplicate keys are errors.
Scenario load_scenario(const std::string& path, const Overrides& overrides = {});
// Same from YAML text (source names the origin in messages).
Scenario parse_scenario(const std::string& yaml_text, const std::string& source,
                        const Overrides& overrides = {});

}  // namespace imacatch::experiment
