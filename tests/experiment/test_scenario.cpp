// Scenario files: the shipped configs load, and bad files name the bad field.
#include "imacatch/experiment/scenario.hpp"

#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace imacatch::experiment;

namespace {
// Returns the error message of parsing `text`, or "" if it parsed. A bad value is a ConfigError,
// unreadable YAML a FileError (the project's two error types, imacatch/error.hpp).
std::string error_of(const std::string& text, const Overrides& ov = {}) {
  try {
    parse_scenario(text, "t.yaml", ov);
  } catch (const imacatch::ConfigError& e) {
    return e.what();
  } catch (const imacatch::FileError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Scenario, ReferenceDropMatchesThePaper) {
  const Scenario s = load_scenario((imacatch::test::config_dir() / "drop-1d.yaml").string());
  EXPECT_EQ(s.name, "drop-1d");
  EXPECT_DOUBLE_EQ(s.ball.release_position_m.z(), 0.67);  // release 0.67 m (paper sec:exp1D)
  EXPECT_DOUBLE_EQ(s.catch_height_m, 0.35);
  EXPECT_DOUBLE_EQ(s.ball.mass_kg, 0.1);
  EXPECT_DOUBLE_EQ(s.ball.radius_m, 0.031);
  EXPECT_DOUBLE_EQ(s.poc.t_poc_s, 0.2);
  EXPECT_DOUBLE_EQ(s.poc.d_lim_m, 0.13);
  EXPECT_DOUBLE_EQ(s.poc.force_threshold_N, 3.0);
}

TEST(Scenario, HigherDropIsTenCentimetresHigher) {
  const Scenario a = load_scenario((imacatch::test::config_dir() / "drop-1d.yaml").string());
  const Scenario b = load_scenario((imacatch::test::config_dir() / "drop-1d-high.yaml").string());
  EXPECT_NEAR(b.ball.release_position_m.z() - a.ball.release_position_m.z(), 0.10, 1e-12);
}

TEST(Scenario, DefaultsWhenEmpty) {
  const Scenario s = parse_scenario("{}", "t.yaml");
  EXPECT_EQ(s.method, "HOLD");
  EXPECT_DOUBLE_EQ(s.ball.restitution, 0.28);  // identified (docs/lab-identification.md)
  EXPECT_DOUBLE_EQ(s.testbed.observer_gain_per_s, 100.0);
  EXPECT_DOUBLE_EQ(s.testbed.reflex_force_N, 20.0);
}

TEST(Scenario, TestbedKeysParseAndValidate) {
  const Scenario s = parse_scenario("testbed:\n  observer_gain_per_s: 75\n  reflex_force_N: 25\n  reflex_threshold_rule: motion\n",
                                    "t.yaml", parse_overrides({"testbed.basket_rim_height_m=0.02"}));
  EXPECT_DOUBLE_EQ(s.testbed.observer_gain_per_s, 75.0);
  EXPECT_DOUBLE_EQ(s.testbed.reflex_force_N, 25.0);
  EXPECT_EQ(s.testbed.reflex_threshold_rule, "motion");
  EXPECT_DOUBLE_EQ(s.testbed.basket_rim_height_m, 0.02);
  std::string e = error_of("testbed:\n  observer_gain_per_s: -3\n");
  EXPECT_NE(e.find("testbed.observer_gain_per_s"), std::string::npos) << e;
  e = error_of("testbed:\n  reflex_threshold_rule: sometimes\n");
  EXPECT_NE(e.find("testbed.reflex_threshold_rule"), std::string::npos) << e;
  e = error_of("testbed:\n  observer_gain: 100\n");  // typo: unknown key
  EXPECT_NE(e.find("testbed.observer_gain"), std::string::npos) << e;
}

TEST(Scenario, UnknownKeyIsNamed) {
  const std::string e = error_of("ball:\n  mas_kg: 0.1\n");
  EXPECT_NE(e.find("ball.mas_kg"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  // The shared "source:line: field: why" form.
  EXPECT_EQ(e.rfind("t.yaml:2: ball.mas_kg: unknown key", 0), 0u) << e;
}

TEST(Scenario, ErrorSiteKeepsTheParts) {
  try {
    parse_scenario("seed: 1\nball:\n  restitution: 1.4\n", "t.yaml");
    FAIL() << "expected ConfigError";
  } catch (const imacatch::ConfigError& e) {
    EXPECT_EQ(e.site().source, "t.yaml");
    EXPECT_EQ(e.site().unit, imacatch::ErrorSite::Unit::line);
    EXPECT_EQ(e.site().position, 3u);
    EXPECT_EQ(e.site().field, "ball.restitution");
    EXPECT_EQ(std::string(e.what()), "t.yaml:3: ball.restitution: " + e.why());
  }
  // A value from --set has no line in the file: the override names it instead.
  const std::string e = error_of("{}", parse_overrides({"ball.restitution=1.4"}));
  EXPECT_EQ(e.rfind("t.yaml: ball.restitution: 1.4 is out of range", 0), 0u) << e;
  EXPECT_NE(e.find("(from --set ball.restitution=1.4)"), std::string::npos) << e;
}

TEST(Scenario, UnknownTopLevelKeyIsNamed) {
  const std::string e = error_of("duraton_s: 1\n");
  EXPECT_NE(e.find("duraton_s: unknown key"), std::string::npos) << e;
}

TEST(Scenario, WrongTypeIsNamed) {
  std::string e = error_of("ball:\n  mass_kg: heavy\n");
  EXPECT_NE(e.find("ball.mass_kg: expected a number, got 'heavy'"), std::string::npos) << e;
  e = error_of("ball: 3\n");
  EXPECT_NE(e.find("ball: expected a mapping"), std::string::npos) << e;
  e = error_of("ball:\n  release_position_m: [0, 0]\n");
  EXPECT_NE(e.find("ball.release_position_m: expected 3 numbers, got 2"), std::string::npos) << e;
  e = error_of("robot:\n  safety: maybe\n");
  EXPECT_NE(e.find("robot.safety: expected true or false"), std::string::npos) << e;
}

TEST(Scenario, OutOfRangeIsNamed) {
  std::string e = error_of("ball:\n  restitution: 1.4\n");
  EXPECT_NE(e.find("ball.restitution: 1.4 is out of range"), std::string::npos) << e;
  e = error_of("duration_s: -1\n");
  EXPECT_NE(e.find("duration_s: -1 is out of range"), std::string::npos) << e;
  e = error_of("ball:\n  release_velocity_mps: [0, 0, 99]\n");
  EXPECT_NE(e.find("ball.release_velocity_mps[2]: 99 is out of range"), std::string::npos) << e;
}

TEST(Scenario, UnknownMethodIsNamed) {
  const std::string e = error_of("method: VM-XYZ\n");
  EXPECT_NE(e.find("method: 'VM-XYZ' is not one of"), std::string::npos) << e;
  EXPECT_TRUE(is_known_method("VM-VIC-DIM"));
  EXPECT_TRUE(is_known_method("FP-KL"));
  EXPECT_FALSE(is_known_method("VM-VIC-DIM-DIM"));
}

TEST(Scenario, SyntaxErrorGivesLine) {
  const std::string e = error_of("ball:\n  mass_kg: [0.1\n");
  EXPECT_NE(e.find("YAML syntax error at line"), std::string::npos) << e;
}

TEST(Scenario, OverridesApplyBeforeValidation) {
  const Scenario s = parse_scenario("ball:\n  mass_kg: 0.1\n", "t.yaml",
                                    parse_overrides({"ball.mass_kg=0.2", "ft_sensor.bandwidth_hz=500", "seed=7"}));
  EXPECT_DOUBLE_EQ(s.ball.mass_kg, 0.2);
  EXPECT_DOUBLE_EQ(s.ft_sensor.bandwidth_hz, 500.0);
  EXPECT_EQ(s.seed, 7u);
  EXPECT_NE(error_of("{}", parse_overrides({"ball.colour=red"})).find("ball.colour: unknown key"), std::string::npos);
  EXPECT_NE(error_of("{}", parse_overrides({"ball.mass_kg=-3"})).find("ball.mass_kg: -3 is out of range"),
            std::string::npos);
  EXPECT_THROW(parse_overrides({"novalue"}), imacatch::ConfigError);
}

TEST(Scenario, ReleaseMustPrecedeEnd) {
  const std::string e = error_of("duration_s: 0.5\nball:\n  release_time_s: 0.6\n");
  EXPECT_NE(e.find("ball.release_time_s"), std::string::npos) << e;
}

TEST(Scenario, MissingFileIsNamed) {
  try {
    load_scenario("/nonexistent/x.yaml");
    FAIL();
  } catch (const imacatch::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.yaml: cannot open"), std::string::npos);
    EXPECT_EQ(e.access(), imacatch::FileError::Access::read);
  }
}

TEST(Scenario, PipelineKeysParseAndValidate) {
  const Scenario a = parse_scenario("catch:\n  height_m: auto\nperception:\n  mode: direct\n  latency_s: 0.01\n", "t.yaml");
  EXPECT_TRUE(a.catch_height_auto);
  EXPECT_EQ(a.perception.mode, "direct");
  EXPECT_DOUBLE_EQ(a.perception.latency_s, 0.01);
  const Scenario b = parse_scenario("catch:\n  height_m: 0.4\n", "t.yaml");
  EXPECT_FALSE(b.catch_height_auto);
  EXPECT_DOUBLE_EQ(b.catch_height_m, 0.4);
  std::string e = error_of("catch:\n  height_m: high\n");
  EXPECT_NE(e.find("catch.height_m"), std::string::npos) << e;
  e = error_of("perception:\n  mode: radar\n");
  EXPECT_NE(e.find("perception.mode"), std::string::npos) << e;
  e = error_of("estimator:\n  filter: 4d\n");
  EXPECT_NE(e.find("estimator.filter"), std::string::npos) << e;
  e = error_of("ball:\n  randomize:\n    velocity_mps: [0, -1, 0]\n");
  EXPECT_NE(e.find("ball.randomize.velocity_mps"), std::string::npos) << e;
}

TEST(Scenario, ThrowMatchesThePaperRange) {
  const Scenario s = load_scenario((imacatch::test::config_dir() / "throw-2d.yaml").string());
  EXPECT_EQ(s.method, "VM-VIC");
  EXPECT_DOUBLE_EQ(s.poc.t_poc_s, 0.15);  // multi-axis POC values (sec:exp:robotparams)
  EXPECT_DOUBLE_EQ(s.poc.d_lim_m, 0.09);
  // The nominal throw, by ballistics: apex and travel to the catching plane within the paper's
  // reported ranges (rose to 0.84-0.98 m, travelled 1.02-1.12 m in y).
  const double g = 9.81, z0 = s.ball.release_position_m.z(), vz = s.ball.release_velocity_mps.z();
  const double apex = z0 + vz * vz / (2 * g);
  const double zc = s.catch_height_m + s.ball.radius_m;
  const double t_c = (vz + std::sqrt(vz * vz + 2 * g * (z0 - zc))) / g;
  const double travel = s.ball.release_velocity_mps.y() * t_c;
  EXPECT_GT(apex, 0.84);
  EXPECT_LT(apex, 0.98);
  EXPECT_GT(travel, 1.02);
  EXPECT_LT(travel, 1.12);
  EXPECT_GT(s.ball.randomize_velocity_mps.norm(), 0.0);
}

TEST(Scenario, StereoAndRedundancyKeysParseAndValidate) {
  const Scenario a = parse_scenario(
      "perception:\n  cameras: 2\n  stereo_a_position_m: [2.0, 0.0, 0.7]\n  stereo_focal_px: 900\n"
      "controller:\n  redundancy_gain: 0\nplanner:\n  orient_basket: true\n  max_tilt_deg: 30\n  angular_speed_max_rps: 2\n",
      "t.yaml");
  EXPECT_EQ(a.perception.cameras, 2);
  EXPECT_DOUBLE_EQ(a.perception.stereo_a_position_m.x(), 2.0);
  EXPECT_DOUBLE_EQ(a.perception.stereo_focal_px, 900.0);
  EXPECT_DOUBLE_EQ(a.redundancy_gain, 0.0);
  EXPECT_TRUE(a.orient_basket);
  EXPECT_DOUBLE_EQ(a.max_tilt_deg, 30.0);
  EXPECT_DOUBLE_EQ(a.angular_speed_max_rps, 2.0);
  const Scenario d = parse_scenario("{}", "t.yaml");
  EXPECT_EQ(d.perception.cameras, 1);
  EXPECT_DOUBLE_EQ(d.redundancy_gain, 20.0);  // control::DimTaskConfig's documented default
  std::string e = error_of("perception:\n  cameras: 3\n");
  EXPECT_NE(e.find("perception.cameras: 3 is out of range"), std::string::npos) << e;
  e = error_of("planner:\n  max_tilt_deg: 90\n");
  EXPECT_NE(e.find("planner.max_tilt_deg: 90 is out of range"), std::string::npos) << e;
  e = error_of("controller:\n  redundancy_gain: -1\n");
  EXPECT_NE(e.find("controller.redundancy_gain: -1 is out of range"), std::string::npos) << e;
  // The pseudo-inverse reading of eq:dm_index: dynamic by default, one of three names.
  EXPECT_EQ(d.dim_inverse, "dynamic");
  EXPECT_EQ(parse_scenario("controller:\n  dim_inverse: momentum\n", "t.yaml").dim_inverse, "momentum");
  EXPECT_DOUBLE_EQ(d.perception.stereo_calibration_half_extent_m, 0.4);
  EXPECT_DOUBLE_EQ(parse_scenario("perception:\n  stereo_calibration_half_extent_m: 0.8\n", "t.yaml")
                       .perception.stereo_calibration_half_extent_m, 0.8);
  e = error_of("perception:\n  stereo_calibration_half_extent_m: 0\n");
  EXPECT_NE(e.find("perception.stereo_calibration_half_extent_m: 0 is out of range"), std::string::npos) << e;
  e = error_of("controller:\n  dim_inverse: walker\n");
  EXPECT_NE(e.find("controller.dim_inverse"), std::string::npos) << e;
  EXPECT_NE(e.find("walker"), std::string::npos) << e;
  EXPECT_DOUBLE_EQ(d.cartesian_speed_fraction, 0.9);
  e = error_of("controller:\n  cartesian_speed_fraction: 1.2\n");
  EXPECT_NE(e.find("controller.cartesian_speed_fraction: 1.2 is out of range"), std::string::npos) << e;
  // The catching surface's top: off by default, a height in range otherwise.
  EXPECT_DOUBLE_EQ(d.catch_surface_top_m, 0.0);
  EXPECT_DOUBLE_EQ(parse_scenario("catch:\n  surface_top_m: 0.75\n", "t.yaml").catch_surface_top_m, 0.75);
  e = error_of("catch:\n  surface_top_m: -0.1\n");
  EXPECT_NE(e.find("catch.surface_top_m: -0.1 is out of range"), std::string::npos) << e;
  e = error_of("catch:\n  surface_top_m: oops\n");
  EXPECT_NE(e.find("catch.surface_top_m"), std::string::npos) << e;
  // The capture radius: unset, the basket's half size minus two ball radii; at most the plate.
  EXPECT_FALSE(d.catch_capture_radius_m.has_value());
  EXPECT_NEAR(d.capture_radius(), d.testbed.basket_half_size_m - 2.0 * d.ball.radius_m, 1e-15);
  EXPECT_NEAR(d.capture_radius(), 0.15 - 0.062, 1e-12);
  EXPECT_DOUBLE_EQ(parse_scenario("catch:\n  capture_radius_m: 0\n", "t.yaml").capture_radius(), 0.0);
  EXPECT_NEAR(parse_scenario("testbed:\n  basket_half_size_m: 0.2\n", "t.yaml").capture_radius(), 0.2 - 0.062, 1e-12);
  e = error_of("catch:\n  capture_radius_m: 0.12\n");  // 0.15 - 0.031 = 0.119 m is the plate's edge
  EXPECT_NE(e.find("catch.capture_radius_m"), std::string::npos) << e;
  EXPECT_NE(e.find("beyond the plate"), std::string::npos) << e;
  e = error_of("catch:\n  capture_radius_m: -0.01\n");
  EXPECT_NE(e.find("catch.capture_radius_m: -0.01 is out of range"), std::string::npos) << e;
  e = error_of("testbed:\n  basket_half_size_m: 0.08\n");  // the default radius 0.018 m fits, and is kept
  EXPECT_EQ(e, "") << e;
  const Scenario t = load_scenario((imacatch::test::config_dir() / "throw-3d-lateral.yaml").string());
  EXPECT_EQ(t.perception.cameras, 2);
  EXPECT_EQ(t.estimator.filter, "3d");
  EXPECT_DOUBLE_EQ(t.ball.randomize_velocity_mps.x(), 0.44);
  EXPECT_FALSE(t.ball.thrower.enabled);
  const Scenario th = load_scenario((imacatch::test::config_dir() / "throw-3d.yaml").string());
  ASSERT_TRUE(th.ball.thrower.enabled);
  EXPECT_EQ(th.ball.thrower.distance_from, ThrowerScenario::From::base);  // 1.5-2.5 m from the robot
  EXPECT_EQ(th.perception.mode, "events");
  EXPECT_EQ(th.perception.cameras, 2);
  {  // bench_planning's Throw3DConfigFacing draws the config's throws from ThrowerScenario's defaults
    const ThrowerScenario def;
    EXPECT_EQ(th.ball.thrower.aim_m, def.aim_m);
    EXPECT_EQ(th.ball.thrower.bearing_deg, def.bearing_deg);
    EXPECT_EQ(th.ball.thrower.distance_m, def.distance_m);
    EXPECT_EQ(th.ball.thrower.release_height_m, def.release_height_m);
    EXPECT_EQ(th.ball.thrower.apex_above_release_m, def.apex_above_release_m);
    EXPECT_EQ(th.ball.thrower.lateral_m, def.lateral_m);
    EXPECT_EQ(th.ball.thrower.along_m, def.along_m);
  }
  EXPECT_DOUBLE_EQ(th.ball.thrower.distance_m(0), 1.5);
  EXPECT_DOUBLE_EQ(th.ball.thrower.distance_m(1), 2.5);
  EXPECT_DOUBLE_EQ(th.ball.thrower.lateral_m, 0.3);
  EXPECT_TRUE(th.ball.randomize_velocity_mps.isZero());
  // ball.throw: ordered ranges, a release above the catching plane, one release model.
  const std::string thr = "ball:\n  release_over_basket: false\n  throw:\n";
  e = error_of(thr + "    distance_m: [2.5, 1.5]\n");
  EXPECT_NE(e.find("ball.throw.distance_m"), std::string::npos) << e;
  EXPECT_NE(e.find("low <= high"), std::string::npos) << e;
  e = error_of(thr + "    release_height_m: [0.2, 1.0]\n    apex_above_release_m: [0.1, 0.4]\n");
  EXPECT_NE(e.find("ball.throw.release_height_m"), std::string::npos) << e;
  EXPECT_NE(e.find("above the catching plane"), std::string::npos) << e;
  e = error_of("ball:\n  throw:\n    lateral_m: 0.2\n");
  EXPECT_NE(e.find("ball.throw: replaces the release state"), std::string::npos) << e;
  e = error_of(thr + "    distance_from: robot\n");
  EXPECT_NE(e.find("ball.throw.distance_from"), std::string::npos) << e;
  e = error_of(thr + "    distance_from: base\n    distance_m: [0.6, 2.5]\n");  // the aim is 0.58 m out
  EXPECT_NE(e.find("ball.throw.distance_m"), std::string::npos) << e;
  EXPECT_NE(e.find("beyond the aim point"), std::string::npos) << e;
  e = error_of(thr + "    distance_m: [1.5]\n");
  EXPECT_NE(e.find("ball.throw.distance_m"), std::string::npos) << e;
  EXPECT_EQ(error_of(thr + "    distance_m: [1.0, 1.2]\n"), "");
}
