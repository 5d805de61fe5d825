#include "imacatch/error.hpp"
#include "imacatch/experiment/trial_setup.hpp"
#include "imacatch/catcher/method.hpp"
#include "imacatch/model/mujoco_robot_model.hpp"
#include "imacatch/sim/pose_capacity.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

namespace imacatch::experiment {

using namespace imacatch::catcher;  // the real-time pipeline this harness drives

namespace {

// The `testbed:` section onto the testbed's configuration.
void apply_testbed_keys(const TestbedScenario& t, sim::TestbedConfig& cfg) {
  cfg.ball.contact_stiffness = t.contact_stiffness_per_s2;
  cfg.ft.anti_alias.order = t.ft_filter_order;
  cfg.ft.anti_alias.cutoff_hz = t.ft_filter_hz;
  cfg.ft.anti_alias.damping_ratio = t.ft_filter_damping;
  sim::SafetyConfig& s = cfg.safety;
  s.observer_gain_per_s = t.observer_gain_per_s;
  s.collision_wrench.head<3>().setConstant(t.reflex_force_N);
  s.collision_torque_Nm.setConstant(t.reflex_torque_Nm);
  s.collision_wrench_nominal.head<3>().setConstant(t.reflex_force_nominal_N);
  s.collision_torque_nominal_Nm.setConstant(t.reflex_torque_nominal_Nm);
  s.threshold_rule = t.reflex_threshold_rule == "nominal" ? sim::ThresholdRule::nominal
                     : t.reflex_threshold_rule == "motion" ? sim::ThresholdRule::motion
                                                            : sim::ThresholdRule::acceleration;
  s.motion_accel_threshold_radps2 = t.reflex_motion_accel_radps2;
  s.torque_sensor_range_Nm = t.torque_sensor_range_Nm;
  if (t.joint_velocity_limits == "max") s.dq_max_radps *= 1.1;  // libfranka 0.9 kMaxJointVelocity
  cfg.basket.half_size_m = t.basket_half_size_m;
  cfg.basket.rim_height_m = t.basket_rim_height_m;
  cfg.basket.rolling_resistance_m = t.rolling_resistance_m;
}

// planner.fp_start: catch_height: an FP method's basket starts at catch.height_m straight below
// the start pose's catching point (same x, y, basket horizontal), by continuation from q0.
void start_fp_at_catch_height(const Scenario& sc, sim::TestbedConfig& cfg) {
  if (sc.fp_start != "catch_height" || parse_method(sc.method).prc != PrcPlanner::fixed_position) return;
  if (sc.catch_height_auto) {
    throw ConfigError(ErrorSite::in_file(sc.source_file, "planner.fp_start"),
                      "catch_height needs a numeric catch.height_m (it is auto); use start_pose");
  }
  const sim::Testbed probe(cfg);
  model::MujocoRobotModel rm(probe.model());
  rm.update(cfg.q0, control::Vec7::Zero());
  Eigen::Vector3d target = rm.catch_position();
  target.z() = sc.catch_height_m;
  control::Vec7 q = cfg.q0;
  if (!sim::solve_basket_pose(rm, sim::panda_limits(), target, q)) {
    throw ConfigError(ErrorSite::in_file(sc.source_file, "planner.fp_start"),
                      "no horizontal-basket pose at catch.height_m = " + std::to_string(sc.catch_height_m) +
                          " below the start pose; use start_pose");
  }
  cfg.q0 = q;
}

}  // namespace

sim::TestbedConfig testbed_config(const Scenario& sc) {
  sim::TestbedConfig cfg;
  if (sc.q0_rad) cfg.q0 = *sc.q0_rad;
  cfg.ball.mass_kg = sc.ball.mass_kg;
  cfg.ball.radius_m = sc.ball.radius_m;
  cfg.ball.restitution = sc.ball.restitution;
  cfg.ball.position_m = sc.ball.release_position_m;
  cfg.ball.velocity_mps = sc.ball.release_velocity_mps;
  cfg.ball.release_time_s = sc.ball.release_time_s;
  cfg.ft.noise_force_N = sc.ft_sensor.noise_force_N;
  cfg.ft.noise_torque_Nm = sc.ft_sensor.noise_torque_Nm;
  cfg.ft.bandwidth_hz = sc.ft_sensor.bandwidth_hz;
  cfg.ft.seed = sc.seed;
  cfg.safety.enabled = sc.safety_enabled;
  apply_testbed_keys(sc.testbed, cfg);
  start_fp_at_catch_height(sc, cfg);
  if (sc.ball.release_over_basket) {
    // Release straight over the basket: read where the catching point starts.
    const sim::Testbed probe(cfg);
    cfg.ball.position_m.head<2>() = probe.truth().catch_pos_m.head<2>();
  }
  // An aimed throw (thrower.hpp), drawn from the seed.
  if (sc.ball.thrower.enabled) {
    constexpr double kGravity = 9.81;  // MuJoCo's default, the testbed's world
    const ThrowRelease r = aimed_throw(sc.ball.thrower, draw_throw(sc.ball.thrower, sc.seed), sc.ball.radius_m, kGravity);
    cfg.ball.position_m = r.position_m;
    cfg.ball.velocity_mps = r.velocity_mps;
  }
  // Randomised release, from the seed only (the same seed gives the same throw).
  if (!sc.ball.randomize_position_m.isZero() || !sc.ball.randomize_velocity_mps.isZero()) {
    std::mt19937_64 rng(sc.seed * 0x9e3779b97f4a7c15ull + 17);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < 3; ++i) cfg.ball.position_m(i) += sc.ball.randomize_position_m(i) * u(rng);
    for (int i = 0; i < 3; ++i) cfg.ball.velocity_mps(i) += sc.ball.randomize_velocity_mps(i) * u(rng);
  }
  return cfg;
}

namespace {

FilterKind filter_kind(const Scenario& sc) {
  const std::string& f = sc.estimator.filter;
  if (f == "1d") return FilterKind::z;
  if (f == "2d") return FilterKind::zy;
  if (f == "3d") return FilterKind::xyz;
  if (sc.ball.thrower.enabled) return FilterKind::xyz;
  const Eigen::Vector3d& v = sc.ball.release_velocity_mps;
  const Eigen::Vector3d& r = sc.ball.randomize_velocity_mps;
  if (v.x() == 0.0 && r.x() == 0.0 && v.y() == 0.0 && r.y() == 0.0) return FilterKind::z;
  if (v.x() == 0.0 && r.x() == 0.0) return FilterKind::zy;
  return FilterKind::xyz;
}

}  // namespace

TrialSetup make_trial_setup(const Scenario& sc) {
  TrialSetup s;
  s.testbed = testbed_config(sc);
  PipelineConfig& p = s.pipeline;
  try {
    p.method = parse_method(sc.method);
  } catch (const ConfigError& e) {
    throw ConfigError(ErrorSite::in_file(sc.source_file, "method"), e.what());
  }
  p.dt_s = s.testbed.control_dt_s;
  // Estimation: the paper's filters and initial guesses (sec:estimator).
  p.filter = filter_kind(sc);
  if (p.filter == FilterKind::xyz && sc.perception.mode == "events" && sc.perception.cameras < 2)
    throw ConfigError(ErrorSite::in_file(sc.source_file, "perception.cameras"),
                      "a 3-D filter needs two event cameras: one camera sees a ray, not a point (set 2)");
  p.kalman.accel_noise_psd = sc.estimator.accel_noise_psd;
  p.kalman.measurement_sigma_m = sc.estimator.measurement_sigma_m;
  // The drop's x, y (not estimated by the 1-D filter) and the throw's plane (not estimated by the
  // 2-D one) are the experiment's geometry: the nominal release point.
  Eigen::Vector3d nominal = s.testbed.ball.position_m;
  if (!sc.ball.randomize_position_m.isZero() || !sc.ball.randomize_velocity_mps.isZero() || sc.ball.thrower.enabled) {
    Scenario plain = sc;
    plain.ball.randomize_position_m.setZero();
    plain.ball.randomize_velocity_mps.setZero();
    plain.ball.thrower.draw = false;  // the nominal throw: mid-ranges, no aim offsets
    nominal = testbed_config(plain).ball.position_m;
  }
  p.x0_position = nominal;
  p.x0_velocity.setZero();
  if (p.filter == FilterKind::z) {
    p.x0_position.z() = 0.7;  // paper: x0 = [0.7, 0]
  } else if (p.filter == FilterKind::zy) {
    p.x0_position.z() = 0.3;  // paper: [p_z, pdot_z, p_y, pdot_y] = [0.3, 1, -1.6, 2.5]
    p.x0_position.y() = -1.6;
    p.x0_velocity = Eigen::Vector3d(0.0, 2.5, 1.0);
  }
  if (sc.estimator.initial_position_m) p.x0_position = *sc.estimator.initial_position_m;
  if (sc.estimator.initial_velocity_mps) p.x0_velocity = *sc.estimator.initial_velocity_mps;
  p.catching.catch_height_m = sc.catch_height_m;
  p.catching.ball_radius_m = sc.ball.radius_m;
  p.catching.unobserved_position = nominal;
  p.catching.surface_top_m = sc.catch_surface_top_m;
  p.catching.capture_radius_m = sc.capture_radius();
  p.catching.reach_radius_m = sc.catch_reach_radius_m;
  // The surface's and the capture's box: the planner's (reachable) x-y box.
  if (sc.catch_surface_top_m > sc.catch_height_m || p.catching.capture_radius_m > 0.0) {
    for (int a = 0; a < 2; ++a) {
      p.catching.workspace_min(a) = std::max(p.catching.workspace_min(a), p.planner.limits.x_min(a));
      p.catching.workspace_max(a) = std::min(p.catching.workspace_max(a), p.planner.limits.x_max(a));
    }
  }
  p.catch_height_auto = sc.catch_height_auto;
  // Planning.
  p.interpolation = sc.interpolation == "euler" ? planning::InterpolationMode::euler : planning::InterpolationMode::linear;
  p.hqp.velocity_feedforward = sc.velocity_feedforward;
  p.hqp.dim_task.gain = sc.redundancy_gain;
  p.hqp.dim_task.inverse = sc.dim_inverse == "momentum"    ? control::DimInverse::momentum
                          : sc.dim_inverse == "kinematic" ? control::DimInverse::kinematic
                                                          : control::DimInverse::dynamic;
  p.orient_basket = sc.orient_basket;
  p.planner.limits.v_max.tail<3>().setConstant(sc.angular_speed_max_rps);
  // Franka's EE speed reflex (1.7 m/s, 2.5 rad/s): the plan's box corner stays at
  // controller.cartesian_speed_fraction of it. The linear axes that move are those of the
  // filter (1-D: z, 2-D: z and y, 3-D: all three); the orientation axes move only when the basket
  // is oriented, about a horizontal axis (two rotation-vector components).
  const double v_cap = sc.cartesian_speed_fraction * s.testbed.safety.ee_lin_vel_max_mps;
  const double w_cap = sc.cartesian_speed_fraction * s.testbed.safety.ee_ang_vel_max_radps;
  const int moving_linear = p.filter == FilterKind::z ? 1 : p.filter == FilterKind::zy ? 2 : 3;
  planning::cap_corner_speed(p.planner.limits, 0, moving_linear, v_cap);
  if (sc.orient_basket) planning::cap_corner_speed(p.planner.limits, 3, 2, w_cap);
  // The CLIK's angular twist is capped (a lagging tilt's catch-up crossed 2.5 rad/s). Its linear
  // twist is not: braking and catch-up commands above v_cap are routine on the 1-D and 2-D
  // catches, where the joint box already bounds what the arm does (capping them changed every
  // throw-2d trial: VME median 2.544 -> 2.587 m/s).
  p.hqp.clik_angular_speed_max = w_cap;
  p.max_tilt_rad = sc.max_tilt_deg * M_PI / 180.0;
  p.fp_profile = sc.fp_profile == "time_optimal" ? PipelineConfig::FpProfile::time_optimal : PipelineConfig::FpProfile::step;
  // Post-catch.
  p.poc.t_poc_s = sc.poc.t_poc_s;
  p.poc.d_lim_m = sc.poc.d_lim_m;
  p.poc.a_max_mps2 = p.planner.limits.a_max(0);
  p.impact.force_threshold_N = sc.poc.force_threshold_N;
  p.impact.dt_s = p.dt_s;
  p.poc_after_tc_s = sc.poc.after_tc_s;
  p.tare_duration_s = std::min(0.05, 0.5 * sc.ball.release_time_s);
  if (p.method.poc == PocStiffness::variable) {
    const std::string path =
        sc.poc.stiffness_model.empty() ? std::string(IMACATCH_MODEL_DIR) + "/stiffness_gmr.json" : sc.poc.stiffness_model;
    s.vic_profile = load_vic_profile(path, sc.source_file + ": poc.stiffness_model");
    p.vic_profile = s.vic_profile.get();
  }
  // Direct perception.
  s.direct.rate_hz = sc.perception.rate_hz;
  s.direct.noise_m = sc.perception.noise_m;
  s.direct.calibration_offset_m = sc.perception.calibration_offset_m;
  s.direct.start_s = sc.ball.release_time_s;
  s.direct.seed = sc.seed;
  return s;
}

EventSensorConfig make_event_sensor_config(const Scenario& sc, const sim::Testbed& bed) {
  sim::CameraInfo cam;
  try {
    cam = bed.camera(sc.perception.camera);
  } catch (const ConfigError& e) {
    throw ConfigError(ErrorSite::in_file(sc.source_file, "perception.camera"), e.what());
  }
  EventSensorConfig c;
  // MuJoCo camera (x right, y up, looking along -z) -> pinhole (x right, y down, z forward).
  Eigen::Matrix3d R_wc;  // world <- pinhole camera
  R_wc.col(0) = cam.R_world_camera.col(0);
  R_wc.col(1) = -cam.R_world_camera.col(1);
  R_wc.col(2) = -cam.R_world_camera.col(2);
  Eigen::Isometry3d T_wc = Eigen::Isometry3d::Identity();
  T_wc.linear() = R_wc;
  T_wc.translation() = cam.position;
  c.camera.world_to_camera = T_wc.inverse();
  c.camera.fx = c.camera.fy = cam.focal_px();
  c.camera.width = cam.width;
  c.camera.height = cam.height;
  c.camera.cx = 0.5 * cam.width;
  c.camera.cy = 0.5 * cam.height;
  c.scene.radius_m = sc.ball.radius_m;
  c.events.noise_rate_hz = sc.perception.event_noise_rate_hz;
  c.events.hot_pixels = sc.perception.event_hot_pixels;
  c.events.hot_pixel_rate_hz = sc.perception.event_hot_pixel_rate_hz;
  c.full_scene = sc.perception.event_scene == "full";
  c.start_s = sc.ball.release_time_s;
  c.testbed = &bed;
  c.events.seed = sc.seed;
  // The ball moves in the plane of its release that the camera faces (its optical axis is the
  // plane's normal): the drop's and the y-z throws' x = const.
  const Eigen::Vector3d release = bed.config().ball.position_m;
  c.plane_normal = -R_wc.col(2);
  c.plane_point = release;
  c.calibration_centre = Eigen::Vector3d(release.x(), sc.ball.release_over_basket ? release.y() : 0.5 * (release.y() + 0.0),
                                         0.6);
  c.calibration_half_extent_m = sc.ball.release_over_basket ? 0.3 : 0.8;
  c.calibration_pairs = sc.perception.calibration_pairs;
  c.calibration_noise_px = sc.perception.calibration_noise_px;
  c.calibration_offset_m = sc.perception.calibration_offset_m;
  c.seed = sc.seed;
  return c;
}

StereoSensorConfig make_stereo_sensor_config(const Scenario& sc, const sim::Testbed& bed) {
  const auto& pe = sc.perception;
  StereoSensorConfig c;
  const std::array<Eigen::Vector3d, 2> positions{pe.stereo_a_position_m, pe.stereo_b_position_m};
  for (std::size_t k = 0; k < 2; ++k) {
    if (!((positions[k] - pe.stereo_target_m).norm() > 0.1))
      throw ConfigError(ErrorSite::in_file(sc.source_file, "perception.stereo_target_m"),
                        "must be more than 0.1 m from both camera positions");
    EventSensorConfig e = make_event_sensor_config(sc, bed);
    e.camera = perception::PinholeCamera::looking_at(positions[k], pe.stereo_target_m, Eigen::Vector3d::UnitZ(),
                                                     pe.stereo_focal_px, pe.stereo_width_px, pe.stereo_height_px);
    e.plane_point = pe.stereo_target_m;  // PUCK's ball radius: its image there
    e.events.seed = sc.seed ^ (0x5a17ull + k);
    c.cameras[k] = e;
  }
  c.calibration_centre = pe.stereo_target_m;
  c.calibration_half_extent_m = pe.stereo_calibration_half_extent_m;
  c.calibration_pairs = pe.calibration_pairs;
  c.calibration_noise_px = pe.calibration_noise_px;
  c.calibration_offset_m = pe.calibration_offset_m;
  c.seed = sc.seed;
  return c;
}

}  // namespace imacatch::experiment
