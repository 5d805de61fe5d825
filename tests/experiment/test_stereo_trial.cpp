// Two event cameras in the testbed (issue 18): the 3-D Kalman estimate fed by the stereo chain
// (two camera models, two EROS + PUCK trackers, fitted pinhole calibrations, triangulation) is
// checked against the testbed's true ball, which the camera chain never sees; one camera with a
// 3-D filter is refused, not guessed.
#include "imacatch/experiment/trial.hpp"
#include "imacatch/experiment/trial_setup.hpp"
#include "imacatch/metrics/metrics.hpp"
#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace {

using namespace imacatch;

// throw-3d with overrides; 1.5 s of its 2.5 s (the contact is at ~0.75 s, and the lock these
// tests guard against came at ~0.9 s) keeps the tests short.
experiment::Scenario throw3d(std::vector<std::pair<std::string, std::string>> ov) {
  ov.insert(ov.begin(), {"duration_s", "1.5"});
  return experiment::load_scenario((test::config_dir() / "throw-3d-lateral.yaml").string(), ov);
}

// The estimate's error (estimate - truth) `lead_s` before the first contact; NaN without one.
Eigen::Vector3d error_before_contact(const metrics::TrialLog& log, double lead_s) {
  const auto contact = std::find_if(log.rows.begin(), log.rows.end(), [](const auto& r) { return r.in_contact; });
  if (contact == log.rows.end()) return Eigen::Vector3d::Constant(std::nan(""));
  const double t = contact->t_s - lead_s;
  const auto at = std::find_if(log.rows.begin(), log.rows.end(), [t](const auto& r) { return r.t_s >= t - 1e-9; });
  return at->ball_est_m - at->ball_x_m;
}

}  // namespace

TEST(StereoTrial, OneCameraWithA3dFilterIsRefused) {
  const experiment::Scenario sc = throw3d({{"perception.cameras", "1"}});
  try {
    (void)experiment::make_trial_setup(sc);
    FAIL() << "one camera was accepted for a 3-D filter";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.site().field, "perception.cameras");
    EXPECT_NE(std::string(e.what()).find("two event cameras"), std::string::npos) << e.what();
  }
}

TEST(StereoTrial, EstimateWithin5mmOfTheTruth100msBeforeTheCatch) {
  std::vector<double> norms;
  for (const char* seed : {"1", "2", "3"}) {
    const experiment::TrialResult r = experiment::run_trial(throw3d({{"seed", seed}}));
    EXPECT_GT(r.stereo_fused, 1000u) << "seed " << seed;
    const Eigen::Vector3d e = error_before_contact(r.log, 0.1);
    ASSERT_TRUE(e.allFinite()) << "seed " << seed << ": no contact or no estimate";
    for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(e(i)), 0.01) << "seed " << seed << " axis " << i;
    norms.push_back(e.norm());
  }
  std::sort(norms.begin(), norms.end());
  EXPECT_LT(norms[1], 0.005);  // the median of three
}

TEST(StereoTrial, TheBasketFacesTheBallWhenOriented) {
  // Seed 1's throw comes in 28 degrees off the vertical; a horizontal basket meets it at that
  // angle, an oriented one (planner.orient_basket) within a few degrees (truth: the testbed's
  // ball velocity and the robot model's basket normal at the first contact).
  const experiment::TrialResult flat = experiment::run_trial(throw3d({{"seed", "1"}, {"planner.orient_basket", "false"}}));
  const experiment::TrialResult facing = experiment::run_trial(throw3d({{"seed", "1"}, {"planner.orient_basket", "true"}}));
  const auto flat_deg = metrics::compute_metrics(flat.log).normal_angle_deg;
  const auto facing_deg = metrics::compute_metrics(facing.log).normal_angle_deg;
  ASSERT_TRUE(flat_deg && facing_deg);
  EXPECT_GT(*flat_deg, 20.0);
  EXPECT_LT(*facing_deg, 5.0);
  // The tilt's catch-up twist used to cross Franka's 2.5 rad/s during the level-out (lock at
  // 2.513 rad/s, 0.17 s after the contact). With the plan's corner and the CLIK's angular twist
  // at controller.cartesian_speed_fraction (0.9) of the limits, the measured EE speeds (testbed
  // truth) stay 10 % clear of them and nothing locks.
  EXPECT_FALSE(facing.log.safety_lock) << facing.log.lock_reason;
  EXPECT_LT(facing.safety_peaks.ee_angular_speed_ratio, 0.9);
  EXPECT_LT(facing.safety_peaks.ee_speed_ratio, 0.9);
}

TEST(StereoTrial, TheLevelOutLeavesTheCLIKItsBox) {
  // Seed 21 (basket facing, tilted ~30 deg at the catch): with the level-out at the planner's
  // 2.25 rad/s the box-limited CLIK fought the joint impedance after the catch, joint 1's torque
  // hit its 87 Nm clamp from 1.14 s and its velocity crossed 2.175 rad/s at 1.337 s (a reflex). With
  // the level-out held to half of the joint box (catcher/level_out.hpp) the arm keeps its torques
  // inside the limits and every joint 10 % clear of its velocity limit (testbed truth).
  const experiment::TrialResult r = experiment::run_trial(throw3d({{"seed", "21"}, {"planner.orient_basket", "true"}}));
  EXPECT_FALSE(r.log.safety_lock) << r.log.lock_reason;
  EXPECT_EQ(metrics::compute_metrics(r.log).torque_saturated, 0);
  EXPECT_LT(r.safety_peaks.joint_velocity_ratio, 0.9);
}

TEST(StereoTrial, TheCatchingSurfaceCatchesAThrowThatLeavesThePlannersBox) {
  // Seed 103 crosses the 0.35 m catching plane outside the planner's x-y box: with the paper's
  // fixed plane no catch is predicted and the ball is never touched; with catch.surface_top_m it
  // is caught higher up its path, inside the box (testbed truth: the basket's catching point at
  // the first contact).
  const auto run = [](const char* top) {  // without the capture radius, which would catch it on the plane
    return experiment::run_trial(throw3d({{"seed", "103"}, {"planner.orient_basket", "true"},
                                          {"perception.mode", "direct"}, {"catch.surface_top_m", top},
                                          {"catch.capture_radius_m", "0"}}));
  };
  const experiment::TrialResult plane = run("0");
  EXPECT_FALSE(metrics::compute_metrics(plane.log).t_contact_s.has_value());
  const experiment::TrialResult surface = run("0.75");
  const metrics::TrialMetrics m = metrics::compute_metrics(surface.log);
  ASSERT_TRUE(m.t_contact_s.has_value());
  const auto contact = std::find_if(surface.log.rows.begin(), surface.log.rows.end(), [](const auto& r) { return r.in_contact; });
  EXPECT_GT(contact->x_m.z(), 0.55);  // well above the 0.35 m plane
  EXPECT_LT(contact->x_m.z(), 0.75 + 0.02);
  EXPECT_GE(contact->x_m.x(), 0.25 - 0.01);  // inside the planner's box (x >= 0.25 m)
  EXPECT_FALSE(surface.log.safety_lock) << surface.log.lock_reason;
  EXPECT_TRUE(m.success);
}

TEST(StereoTrial, TheCaptureRadiusCatchesAThrowCrossingJustOutsideTheBox) {
  // Seed 16 crosses the catching plane at x = 0.17 m, 0.08 m outside the planner's x >= 0.25 m:
  // with the paper's fixed box (capture radius 0) no catch is predicted and the ball is never
  // touched; with the default radius (basket half size - 2 ball radii = 0.088 m) the basket goes
  // to the box's nearest point and the ball lands on the plate, off its centre.
  const auto run = [](std::vector<std::pair<std::string, std::string>> extra) {
    // The whole 2.5 s trial: at 1.5 s the ball, landed off the centre, still rolls in the basket.
    std::vector<std::pair<std::string, std::string>> ov{{"seed", "16"}, {"planner.orient_basket", "true"},
                                                        {"perception.mode", "direct"}, {"duration_s", "2.5"}};
    ov.insert(ov.end(), extra.begin(), extra.end());
    return experiment::run_trial(throw3d(ov));
  };
  const experiment::TrialResult fixed = run({{"catch.capture_radius_m", "0"}});
  EXPECT_FALSE(metrics::compute_metrics(fixed.log).t_contact_s.has_value());
  const experiment::TrialResult captured = run({});
  const metrics::TrialMetrics m = metrics::compute_metrics(captured.log);
  ASSERT_TRUE(m.t_contact_s.has_value());
  const auto contact = std::find_if(captured.log.rows.begin(), captured.log.rows.end(), [](const auto& r) { return r.in_contact; });
  EXPECT_LT(contact->ball_x_m.x(), 0.25 - 0.05);  // the ball itself comes down outside the box
  const double offset = (contact->ball_x_m - contact->x_m).head<2>().norm();
  EXPECT_GT(offset, 0.05);   // off the basket's centre,
  EXPECT_LT(offset, 0.15);   // but on its 0.15 m half-size plate
  EXPECT_FALSE(captured.log.safety_lock) << captured.log.lock_reason;
  EXPECT_TRUE(m.success);
}

TEST(StereoTrial, TheReachRadiusKeepsAFarCatchInsideTheArmsReach) {
  // Seed 46 crosses the catching plane 0.82 m from the base's z axis, beyond the static reach
  // (0.765 m, pose-capacity --reach). Caught there (no reach radius, basket 0.79 m out), the
  // stretched arm cannot brake the catch velocity: joint 2 keeps turning at ~1 rad/s towards its
  // limit under a -75 N m command and runs into its end stop 0.18 s after the contact (link-side
  // torque 118 N m, a torque-sensor range lock). With throw-3d's reach radius (0.74 m) the basket
  // catches it 0.74 m out, the ball landing off the basket's centre (within the capture radius),
  // and nothing clamps or locks (testbed truth).
  const auto run = [](std::vector<std::pair<std::string, std::string>> extra) {
    // The whole 2.5 s trial: at 1.5 s the ball still rolls in the basket.
    std::vector<std::pair<std::string, std::string>> ov{{"seed", "46"}, {"perception.mode", "direct"}, {"duration_s", "2.5"}};
    ov.insert(ov.end(), extra.begin(), extra.end());
    return experiment::run_trial(throw3d(ov));
  };
  const experiment::TrialResult far = run({{"catch.reach_radius_m", "0"}});
  EXPECT_TRUE(far.log.safety_lock);
  const experiment::TrialResult reach = run({});
  const metrics::TrialMetrics m = metrics::compute_metrics(reach.log);
  ASSERT_TRUE(m.t_contact_s.has_value());
  const auto contact = std::find_if(reach.log.rows.begin(), reach.log.rows.end(), [](const auto& r) { return r.in_contact; });
  EXPECT_GT(contact->ball_x_m.head<2>().norm(), 0.74 + 0.05);  // the ball comes down beyond the reach
  EXPECT_LT(contact->x_m.head<2>().norm(), 0.74 + 0.005);      // the basket stays inside it
  EXPECT_FALSE(reach.log.safety_lock) << reach.log.lock_reason;
  EXPECT_EQ(m.torque_saturated, 0);
  EXPECT_LT(reach.safety_peaks.joint_velocity_ratio, 0.95);
  EXPECT_TRUE(m.success);
}
