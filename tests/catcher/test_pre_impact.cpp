// What each method does between the end of the estimated trajectory (t >= t_c) and the detected
// impact (paper sec:exp1D, the paragraph on x~), and at the impact:
//
//   method            t_c .. impact                                  at the detected impact
//   VM-VIC            POC starts at t_c by itself (continuous          (POC already running)
//                     velocity reference, learned stiffness)
//   VM-KL/KH, VM-SIC  previous position, zero velocity (hold),         POC starts; SIC K_H -> K_L
//   FP-KL/KH          stiffness unchanged (SIC stays at K_H)
//
// The pipeline runs on the testbed but sees a *virtual* ball (free fall over the basket) while
// the testbed's ball falls far away, so no contact happens by itself; the impact is then injected
// as a 10 N force step on the F/T reading 40 ms after t_c.
#include "imacatch/catcher/pipeline.hpp"
#include "imacatch/experiment/scenario.hpp"
#include "imacatch/experiment/trial.hpp"
#include "imacatch/model/mujoco_robot_model.hpp"
#include "imacatch/control/stiffness_policy.hpp"
#include "imacatch/sim/testbed.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "pre_impact_observer.hpp"
#include "test_paths.hpp"

namespace {

using namespace imacatch;

constexpr double kRelease = 0.1, kZ0 = 0.67, kG = 9.81;

using Observed = test::PreImpactObserved;

Observed run(const std::string& method) {
  const experiment::Scenario sc = experiment::load_scenario(
      (test::config_dir() / "drop-1d.yaml").string(),
      {{"method", method}, {"perception.mode", "direct"}, {"ball.release_over_basket", "false"},
       {"ball.release_position_m", "[0.45, 0.9, 0.67]"}});  // the real ball falls 0.9 m to the side
  sim::Testbed bed(experiment::testbed_config(sc));
  model::MujocoRobotModel model(bed.model()), scratch(bed.model());
  control::FunctionStiffnessProfile profile([](const control::StiffnessInput&) { return control::Vec6::Constant(150.0); });
  catcher::PipelineConfig pc;
  pc.method = catcher::parse_method(method);
  pc.vic_profile = &profile;
  pc.catching.unobserved_position = bed.truth().catch_pos_m;
  catcher::CatchingPipeline p(pc, model, &scratch);

  Observed o;
  for (int k = 0; k < 600; ++k) {
    const sim::Measurements& m = bed.measure();
    if (m.t_s >= kRelease && k % 2 == 0) {
      const double dt = m.t_s - kRelease;
      p.add_measurement({m.t_s, Eigen::Vector3d(pc.catching.unobserved_position.x(), pc.catching.unobserved_position.y(),
                                                kZ0 - 0.5 * kG * dt * dt)});
    }
    catcher::RobotInput in;
    in.t_s = m.t_s;
    in.q = m.q;
    in.dq = m.dq;
    in.force_world_N = m.force_world_N;
    if (o.impact_active(m.t_s)) in.force_world_N.z() += 10.0;
    p.tick(in);
    const catcher::PipelineState& s = p.state();
    o.record(s);
    bed.step(s.tau);
  }
  return o;
}

// Ballistic truth of the virtual ball: t_c where its centre passes the catch plane + radius.
double ballistic_tc() { return kRelease + std::sqrt(2.0 * (kZ0 - (0.35 + 0.031)) / kG); }

}  // namespace

TEST(PreImpact, VicStartsPostCatchAtTheEndOfTheEstimatedTrajectory) {
  const Observed o = run("VM-VIC");
  ASSERT_TRUE(std::isfinite(o.t_c));
  EXPECT_NEAR(o.t_c, ballistic_tc(), 0.005);
  EXPECT_FALSE(o.poc_by_force);
  EXPECT_NEAR(o.t_poc, o.t_c, 1.5e-3);  // the first tick at or after t_c
  EXPECT_TRUE(std::isnan(o.t_hold));
  // The reference keeps moving down after t_c (continuous velocity into the POC cubic).
  EXPECT_LT(o.zd_before_impact, o.zd_at_tc - 0.01);
  // The learned profile from the start of POC: K_p leaves K_H before any contact.
  EXPECT_LT(o.kp_before_impact, 0.5 * control::kKH);
}

class HoldUntilImpact : public ::testing::TestWithParam<const char*> {};

TEST_P(HoldUntilImpact, HoldsPreviousPositionWithZeroVelocityThenStartsPocAtTheImpact) {
  const std::string method = GetParam();
  const Observed o = run(method);
  ASSERT_TRUE(std::isfinite(o.t_c));
  EXPECT_NEAR(o.t_hold, o.t_c, 1.5e-3) << method;
  EXPECT_EQ(o.max_vd_in_hold, 0.0) << method;                      // zero velocity reference
  EXPECT_NEAR(o.zd_before_impact, o.zd_at_tc, 1e-12) << method;    // previous position, held
  EXPECT_FALSE(o.replanned_in_hold) << method;
  EXPECT_TRUE(o.poc_by_force) << method;
  EXPECT_GT(o.t_poc, o.t_c + 0.039) << method;  // POC only at the injected impact
  const bool sic = method.rfind("VM-SIC", 0) == 0;
  // The redundancy level (-DIM/-RMM) runs until the detected impact, then is off.
  const bool level = method.size() > 4 && (method.substr(method.size() - 4) == "-DIM" || method.substr(method.size() - 4) == "-RMM");
  EXPECT_EQ(o.level_on_before_impact, level) << method;
  EXPECT_FALSE(o.level_on_after_impact) << method;
  const double kp_before = method.find("KL") != std::string::npos ? control::kKL : control::kKH;
  EXPECT_DOUBLE_EQ(o.kp_before_impact, kp_before) << method;  // SIC keeps K_H until the impact
  EXPECT_DOUBLE_EQ(o.kp_after_impact, sic ? control::kKL : kp_before) << method;
}

INSTANTIATE_TEST_SUITE_P(Methods, HoldUntilImpact,
                         ::testing::Values("VM-KL", "VM-KH", "VM-SIC", "FP-KL", "FP-KH", "VM-KH-RMM", "VM-SIC-DIM"));
