#include "imacatch/error.hpp"
#include "imacatch/experiment/scenario.hpp"

#include "yaml_reader.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace imacatch::experiment {


const std::vector<std::string>& known_methods() {
  static const std::vector<std::string> methods = [] {
    std::vector<std::string> m{"HOLD"};
    for (const char* base : {"FP-KL", "FP-KH", "VM-KL", "VM-KH", "VM-SIC", "VM-VIC"}) {
      m.emplace_back(base);
      m.emplace_back(std::string(base) + "-DIM");
      m.emplace_back(std::string(base) + "-RMM");
    }
    return m;
  }();
  return methods;
}

bool is_known_method(const std::string& method) {
  for (const auto& m : known_methods())
    if (m == method) return true;
  return false;
}

Overrides parse_overrides(const std::vector<std::string>& assignments) {
  Overrides out;
  for (const auto& a : assignments) {
    const auto eq = a.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw ConfigError("--set '" + a + "'", "expected key=value (e.g. ball.restitution=0.5)");
    }
    out.emplace_back(a.substr(0, eq), a.substr(eq + 1));
  }
  return out;
}

namespace {

void apply_override(YAML::Node& root, const std::string& source, const std::string& key, const std::string& value) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) {
    if (p.empty()) throw ConfigError(ErrorSite::in_file(source, "--set " + key), "empty key component");
    parts.push_back(p);
  }
  YAML::Node parsed;
  try {
    parsed = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw ConfigError(ErrorSite::in_file(source, "--set " + key), "cannot parse value '" + value + "': " + e.msg);
  }
  // Walk with explicit node copies (yaml-cpp nodes are handles).
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node cur = chain.back();
    if (!cur.IsMap() && !cur.IsNull()) {
      throw ConfigError(ErrorSite::in_file(source, "--set " + key), "'" + parts[i] + "' is inside a non-mapping value");
    }
    YAML::Node next = cur[parts[i]];
    if (!next) {
      cur[parts[i]] = YAML::Node(YAML::NodeType::Map);
      next = cur[parts[i]];
    }
    chain.push_back(next);
  }
  YAML::Node parent = chain.back();
  if (!parent.IsMap() && !parent.IsNull()) {
    throw ConfigError(ErrorSite::in_file(source, "--set " + key), "parent is not a mapping");
  }
  parent[parts.back()] = parsed;
}

Eigen::VectorXd v3(const Eigen::Vector3d& v) { return Eigen::VectorXd(v); }

// The scenario file's `catch:` section.
void read_catch(YamlReader& top, Scenario& s) {
  YamlReader c = top.child("catch");
  if (c.has("height_m") && c.text("height_m", "") == "auto") {
    s.catch_height_auto = true;
  } else {
    s.catch_height_m = c.number("height_m", s.catch_height_m, kCatchHeightRange.lo, kCatchHeightRange.hi);
  }
  s.catch_surface_top_m = c.number("surface_top_m", s.catch_surface_top_m, 0.0, kCatchHeightRange.hi);
  if (c.has("capture_radius_m")) s.catch_capture_radius_m = c.number("capture_radius_m", 0.0, 0.0, 0.3);
  s.catch_reach_radius_m = c.number("reach_radius_m", s.catch_reach_radius_m, 0.0, 1.5);
  c.finish();
}

// The scenario file's `planner:` section.
void read_planner(YamlReader& top, Scenario& s) {
  YamlReader p = top.child("planner");
  s.interpolation = p.choice("interpolation", s.interpolation, {"linear", "euler"});
  s.fp_profile = p.choice("fp_profile", s.fp_profile, {"step", "time_optimal"});
  s.fp_start = p.choice("fp_start", s.fp_start, {"catch_height", "start_pose"});
  s.orient_basket = p.boolean("orient_basket", s.orient_basket);
  s.max_tilt_deg = p.number("max_tilt_deg", s.max_tilt_deg, 0.0, 80.0);
  s.angular_speed_max_rps = p.number("angular_speed_max_rps", s.angular_speed_max_rps, 0.1, 2.5);
  p.finish();
}

// The scenario file's `controller:` section.
void read_controller(YamlReader& top, Scenario& s) {
  YamlReader c = top.child("controller");
  s.velocity_feedforward = c.number("velocity_feedforward", s.velocity_feedforward, 0.0, 2.0);
  s.redundancy_gain = c.number("redundancy_gain", s.redundancy_gain, 0.0, 1000.0);
  s.dim_inverse = c.choice("dim_inverse", s.dim_inverse, {"dynamic", "momentum", "kinematic"});
  s.cartesian_speed_fraction = c.number("cartesian_speed_fraction", s.cartesian_speed_fraction, 0.1, 1.0);
  c.finish();
}

// The scenario file's `perception:` section.
void read_perception(YamlReader& top, Scenario& s) {
  YamlReader p = top.child("perception");
  auto& pe = s.perception;
  pe.mode = p.choice("mode", pe.mode, {"events", "direct"});
  pe.rate_hz = p.number("rate_hz", pe.rate_hz, kRateHzRange.lo, kRateHzRange.hi);
  pe.noise_m = p.number("noise_m", pe.noise_m, kNoiseRange.lo, kNoiseRange.hi);
  pe.latency_s = p.number("latency_s", pe.latency_s, 0.0, 0.5);
  pe.dropout = p.number("dropout", pe.dropout, 0.0, 1.0);
  pe.calibration_offset_m = p.vector("calibration_offset_m", v3(pe.calibration_offset_m), -1.0, 1.0);
  pe.camera = p.text("camera", pe.camera);
  pe.event_noise_rate_hz = p.number("event_noise_rate_hz", pe.event_noise_rate_hz, 0.0, 100.0);
  pe.event_scene = p.choice("event_scene", pe.event_scene, {"full", "ball"});
  pe.event_hot_pixels = static_cast<int>(p.integer("event_hot_pixels", pe.event_hot_pixels, 0, 100000));
  pe.event_hot_pixel_rate_hz = p.number("event_hot_pixel_rate_hz", pe.event_hot_pixel_rate_hz, 0.0, 1e5);
  pe.calibration_pairs = static_cast<int>(p.integer("calibration_pairs", pe.calibration_pairs, 5, 10000));
  pe.calibration_noise_px = p.number("calibration_noise_px", pe.calibration_noise_px, 0.0, 20.0);
  pe.cameras = static_cast<int>(p.integer("cameras", pe.cameras, 1, 2));
  pe.stereo_a_position_m = p.vector("stereo_a_position_m", v3(pe.stereo_a_position_m), -10.0, 10.0);
  pe.stereo_b_position_m = p.vector("stereo_b_position_m", v3(pe.stereo_b_position_m), -10.0, 10.0);
  pe.stereo_target_m = p.vector("stereo_target_m", v3(pe.stereo_target_m), -10.0, 10.0);
  pe.stereo_calibration_half_extent_m =
      p.number("stereo_calibration_half_extent_m", pe.stereo_calibration_half_extent_m, 0.05, 5.0);
  pe.stereo_focal_px = p.number("stereo_focal_px", pe.stereo_focal_px, 50.0, 1e4);
  pe.stereo_width_px = static_cast<int>(p.integer("stereo_width_px", pe.stereo_width_px, 16, 4096));
  pe.stereo_height_px = static_cast<int>(p.integer("stereo_height_px", pe.stereo_height_px, 16, 4096));
  p.finish();
}

// The scenario file's `estimator:` section.
void read_estimator(YamlReader& top, Scenario& s) {
  YamlReader e = top.child("estimator");
  auto& es = s.estimator;
  es.filter = e.choice("filter", es.filter, {"auto", "1d", "2d", "3d"});
  es.accel_noise_psd = e.number("accel_noise_psd", es.accel_noise_psd, 0.0, 1e3);
  es.measurement_sigma_m = e.number("measurement_sigma_m", es.measurement_sigma_m, 1e-6, 1.0);
  if (e.has("initial_position_m"))
    es.initial_position_m = Eigen::Vector3d(e.vector("initial_position_m", Eigen::VectorXd::Zero(3), -10.0, 10.0));
  if (e.has("initial_velocity_mps"))
    es.initial_velocity_mps = Eigen::Vector3d(e.vector("initial_velocity_mps", Eigen::VectorXd::Zero(3), -30.0, 30.0));
  e.finish();
}

// The scenario file's `robot:` section.
void read_robot(YamlReader& top, Scenario& s) {
  YamlReader r = top.child("robot");
  if (r.has("q0_rad")) {
    const Eigen::VectorXd q = r.vector("q0_rad", Eigen::VectorXd::Zero(7), -3.8, 3.8);
    s.q0_rad = q;
  }
  s.safety_enabled = r.boolean("safety", s.safety_enabled);
  r.finish();
}

// The scenario file's `ball:` section.
// ball.throw (thrower.hpp): present = an aimed throw per seed.
void read_thrower(YamlReader& b, ThrowerScenario& t) {
  if (!b.has("throw")) return;
  YamlReader r = b.child("throw");
  t.enabled = true;
  t.aim_m = r.vector("aim_m", v3(t.aim_m), -3.0, 3.0);
  t.bearing_deg = r.number("bearing_deg", t.bearing_deg, -180.0, 180.0);
  t.distance_m = r.vector("distance_m", Eigen::VectorXd(t.distance_m), 0.3, 10.0);
  const std::string from = r.choice("distance_from", t.distance_from == ThrowerScenario::From::base ? "base" : "aim",
                                    {"aim", "base"});
  t.distance_from = from == "base" ? ThrowerScenario::From::base : ThrowerScenario::From::aim;
  t.release_height_m = r.vector("release_height_m", Eigen::VectorXd(t.release_height_m), 0.0, 3.0);
  t.apex_above_release_m = r.vector("apex_above_release_m", Eigen::VectorXd(t.apex_above_release_m), 0.0, 3.0);
  t.lateral_m = r.number("lateral_m", t.lateral_m, 0.0, 1.0);
  t.along_m = r.number("along_m", t.along_m, 0.0, 1.0);
  r.finish();
}

void read_ball(YamlReader& top, Scenario& s) {
  YamlReader b = top.child("ball");
  auto& ball = s.ball;
  ball.mass_kg = b.number("mass_kg", ball.mass_kg, 1e-3, 5.0);
  ball.radius_m = b.number("radius_m", ball.radius_m, 0.005, 0.2);
  ball.restitution = b.number("restitution", ball.restitution, 0.05, 0.95);
  ball.release_over_basket = b.boolean("release_over_basket", ball.release_over_basket);
  ball.release_position_m = b.vector("release_position_m", v3(ball.release_position_m), -5.0, 5.0);
  ball.release_velocity_mps = b.vector("release_velocity_mps", v3(ball.release_velocity_mps), -20.0, 20.0);
  ball.release_time_s = b.number("release_time_s", ball.release_time_s, 0.0, 10.0);
  {
    YamlReader r = b.child("randomize");
    ball.randomize_position_m = r.vector("position_m", v3(ball.randomize_position_m), 0.0, 2.0);
    ball.randomize_velocity_mps = r.vector("velocity_mps", v3(ball.randomize_velocity_mps), 0.0, 10.0);
    r.finish();
  }
  read_thrower(b, ball.thrower);
  b.finish();
}

// The scenario file's `ft_sensor:` section.
void read_ft_sensor(YamlReader& top, Scenario& s) {
  YamlReader f = top.child("ft_sensor");
  auto& ft = s.ft_sensor;
  ft.noise_force_N = f.number("noise_force_N", ft.noise_force_N, 0.0, 100.0);
  ft.noise_torque_Nm = f.number("noise_torque_Nm", ft.noise_torque_Nm, 0.0, 10.0);
  ft.bandwidth_hz = f.number("bandwidth_hz", ft.bandwidth_hz, 0.0, 5000.0);
  ft.delay_s = f.number("delay_s", ft.delay_s, 0.0, 0.5);
  f.finish();
}

// The scenario file's `poc:` section.
void read_poc(YamlReader& top, Scenario& s) {
  YamlReader p = top.child("poc");
  auto& poc = s.poc;
  poc.t_poc_s = p.number("t_poc_s", poc.t_poc_s, kTPocRange.lo, kTPocRange.hi);
  poc.d_lim_m = p.number("d_lim_m", poc.d_lim_m, 0.0, 1.0);
  poc.force_threshold_N = p.number("force_threshold_N", poc.force_threshold_N, kForceThresholdRange.lo,
                                   kForceThresholdRange.hi);
  poc.stiffness_model = p.text("stiffness_model", poc.stiffness_model);
  poc.after_tc_s = p.number("after_tc_s", poc.after_tc_s, -0.5, 1.0);
  p.finish();
}

// The scenario file's `testbed:` section.
void read_testbed(YamlReader& top, Scenario& s) {
  YamlReader t = top.child("testbed");
  auto& tb = s.testbed;
  tb.contact_stiffness_per_s2 = t.number("contact_stiffness_per_s2", tb.contact_stiffness_per_s2, 10.0, 1.6e7);
  tb.ft_filter_order = static_cast<int>(t.integer("ft_filter_order", tb.ft_filter_order, 0, 2));
  tb.ft_filter_hz = t.number("ft_filter_hz", tb.ft_filter_hz, 1.0, 2000.0);
  tb.ft_filter_damping = t.number("ft_filter_damping", tb.ft_filter_damping, 0.05, 5.0);
  tb.observer_gain_per_s = t.number("observer_gain_per_s", tb.observer_gain_per_s, 1.0, 900.0);
  tb.reflex_force_N = t.number("reflex_force_N", tb.reflex_force_N, 0.1, 1000.0);
  tb.reflex_torque_Nm = t.number("reflex_torque_Nm", tb.reflex_torque_Nm, 0.1, 1000.0);
  tb.reflex_force_nominal_N = t.number("reflex_force_nominal_N", tb.reflex_force_nominal_N, 0.1, 1000.0);
  tb.reflex_torque_nominal_Nm = t.number("reflex_torque_nominal_Nm", tb.reflex_torque_nominal_Nm, 0.1, 1000.0);
  tb.reflex_threshold_rule = t.choice("reflex_threshold_rule", tb.reflex_threshold_rule, {"acceleration", "nominal", "motion"});
  tb.reflex_motion_accel_radps2 = t.number("reflex_motion_accel_radps2", tb.reflex_motion_accel_radps2, 0.0, 1000.0);
  tb.torque_sensor_range_Nm = t.number("torque_sensor_range_Nm", tb.torque_sensor_range_Nm, 0.0, 1000.0);
  tb.joint_velocity_limits = t.choice("joint_velocity_limits", tb.joint_velocity_limits, {"soft", "max"});
  tb.basket_half_size_m = t.number("basket_half_size_m", tb.basket_half_size_m, 0.04, 0.3);
  tb.basket_rim_height_m = t.number("basket_rim_height_m", tb.basket_rim_height_m, 0.0, 0.1);
  tb.rolling_resistance_m = t.number("rolling_resistance_m", tb.rolling_resistance_m, 0.0, 0.05);
  t.finish();
}

// Constraints between keys of different sections.
// ball.throw: ordered ranges, a release above the catching plane, no second release model.
void check_thrower(const Scenario& s, const std::string& source) {
  const ThrowerScenario& t = s.ball.thrower;
  if (!t.enabled) return;
  auto ordered = [&](const Eigen::Vector2d& r, const char* key) {
    if (r(0) > r(1))
      throw ConfigError(ErrorSite::in_file(source, std::string("ball.throw.") + key),
                        "[" + std::to_string(r(0)) + ", " + std::to_string(r(1)) + "] must be [low, high] with low <= high");
  };
  ordered(t.distance_m, "distance_m");
  // From the base, the nearest thrower must stand beyond the aim point (0.3 m at least, as the
  // shortest distance from the aim).
  const double s_min = offset_along_bearing(t, t.distance_m(0));
  if (!(s_min >= 0.3))
    throw ConfigError(ErrorSite::in_file(source, "ball.throw.distance_m"),
                      "the nearest thrower (" + std::to_string(t.distance_m(0)) +
                          " m from the base) must stand at least 0.3 m beyond the aim point along ball.throw.bearing_deg");
  ordered(t.release_height_m, "release_height_m");
  ordered(t.apex_above_release_m, "apex_above_release_m");
  // The ball must come down through the catching plane: every throw's apex above it (a release
  // below the plane, as the paper's throws from z = 0.3 m, rises through it first).
  const double lowest_apex = t.release_height_m(0) + t.apex_above_release_m(0);
  if (lowest_apex <= t.aim_m.z() + s.ball.radius_m)
    throw ConfigError(ErrorSite::in_file(source, "ball.throw.release_height_m"),
                      "the lowest apex (lowest release + lowest apex_above_release_m = " + std::to_string(lowest_apex) +
                          " m) must be above the catching plane (aim_m z + ball.radius_m = " +
                          std::to_string(t.aim_m.z() + s.ball.radius_m) + " m)");
  if (s.ball.release_over_basket || !s.ball.randomize_position_m.isZero() || !s.ball.randomize_velocity_mps.isZero())
    throw ConfigError(ErrorSite::in_file(source, "ball.throw"),
                      "replaces the release state: set ball.release_over_basket: false and remove ball.randomize");
}

void check_cross_fields(const Scenario& s, const std::string& source) {
  if (s.testbed.basket_half_size_m <= s.ball.radius_m) {
    throw ConfigError(ErrorSite::in_file(source, "testbed.basket_half_size_m"),
                      std::to_string(s.testbed.basket_half_size_m) + " must be larger than ball.radius_m (" +
                          std::to_string(s.ball.radius_m) + ")");
  }

  const double plate = s.testbed.basket_half_size_m - s.ball.radius_m;  // farthest centre on the plate
  if (s.capture_radius() > plate) {
    throw ConfigError(ErrorSite::in_file(source, s.catch_capture_radius_m ? "catch.capture_radius_m" : "testbed.basket_half_size_m"),
                      std::to_string(s.capture_radius()) + " m capture radius: the ball's centre would land beyond the plate (" +
                          "testbed.basket_half_size_m - ball.radius_m = " + std::to_string(plate) + " m)");
  }
  check_thrower(s, source);
  if (s.ball.release_time_s >= s.duration_s) {
    throw ConfigError(ErrorSite::in_file(source, "ball.release_time_s"),
                      std::to_string(s.ball.release_time_s) + " must be before the end of the trial (duration_s = " +
                          std::to_string(s.duration_s) + ")");
  }
}

Scenario read(YAML::Node root, const std::string& source, const YamlReader::OverrideNames& set_names) {
  Scenario s;
  s.source_file = source;
  YamlReader top(root, source, "", &set_names);
  s.name = top.text("scenario", "unnamed");
  s.method = top.choice("method", s.method, known_methods());
  s.duration_s = top.number("duration_s", s.duration_s, 0.01, 60.0);
  s.seed = static_cast<std::uint64_t>(top.integer("seed", 1, 0, kMaxSeed));

  read_catch(top, s);
  read_planner(top, s);
  read_controller(top, s);
  read_perception(top, s);
  read_estimator(top, s);
  read_robot(top, s);
  read_ball(top, s);
  read_ft_sensor(top, s);
  read_poc(top, s);
  read_testbed(top, s);
  top.finish();
  check_cross_fields(s, source);
  return s;
}

YAML::Node parse_yaml(const std::string& yaml_text, const std::string& source) {
  try {
    return YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw FileError(ErrorSite::at_line(source, static_cast<std::uint64_t>(e.mark.line + 1)),
                    "YAML syntax error at line " + std::to_string(e.mark.line + 1) + ", column " +
                        std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
}

Scenario from_root(YAML::Node root, const std::string& source, const Overrides& overrides) {
  if (!root || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  YamlReader::OverrideNames set_names;
  for (const auto& [k, v] : overrides) {
    apply_override(root, source, k, v);
    set_names[k] = "--set " + k + "=" + (v.size() <= 32 ? v : v.substr(0, 24) + "...");
  }
  return read(root, source, set_names);
}

}  // namespace

Scenario parse_scenario(const std::string& yaml_text, const std::string& source, const Overrides& overrides) {
  return from_root(parse_yaml(yaml_text, source), source, overrides);
}

Scenario load_scenario(const std::string& path, const Overrides& overrides) {
  // A scenario file must be a regular file with at least one key: a folder, an empty file or a
  // file of comments would otherwise run the default scenario without a word.
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw FileError(path, "cannot open scenario file (no such file)");
  if (!std::filesystem::is_regular_file(status)) throw FileError(path, "not a regular file (a scenario is a YAML file)");
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open scenario file");
  std::stringstream ss;
  ss << in.rdbuf();
  const YAML::Node root = parse_yaml(ss.str(), path);
  if (!root || root.IsNull()) {
    throw FileError(path, "no keys (the file is empty or only comments); a scenario needs at least "
                          "'scenario: NAME' (see configs/drop-1d.yaml)");
  }
  return from_root(root, path, overrides);
}

}  // namespace imacatch::experiment
