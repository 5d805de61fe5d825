// The real-time catching pipeline closed loop without the simulator: the analytic Panda's
// rigid-arm plant (model/) stands in for the robot, a virtual ball in free fall over the basket
// for perception, and the impact is injected as a 10 N step on the F/T reading 40 ms after t_c.
// Checked against the paper (sec:exp1D, the paragraph on x~): VIC starts POC at the end of the
// estimated trajectory by itself; the other methods hold the previous position with zero velocity
// until the detected impact, and SIC switches K_H -> K_L only then. Also: VM meets the ball moving
// down, the tick allocates nothing (malloc counted), and the run is deterministic.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "pre_impact_observer.hpp"
#include "imacatch/catcher/pipeline.hpp"
#include "imacatch/control/stiffness_policy.hpp"
#include "imacatch/model/analytic_panda_model.hpp"
#include "imacatch/model/rigid_arm_plant.hpp"

namespace {

using namespace imacatch;
using control::Vec7;

constexpr double kRelease = 0.1, kZ0 = 0.67, kG = 9.81;
// The drop scenarios' start pose (configs/drop-1d.yaml robot.q0_rad: basket at (0.56, 0, 0.47)).
const Vec7 kQ0 = (Vec7() << 1.245384, 1.140781, -1.392532, -2.084412, -1.878111, 1.218334, -0.449247).finished();

struct Observed : test::PreImpactObserved {
  double vz_at_tc = NAN, z_at_tc = NAN, zd_tc = NAN, vzd_at_tc = NAN;  // the last tick before t_c
  double first_order_lag = 0.0;  // e' = xdot_d - K_p e integrated over the reference (z)
  std::size_t tick_allocations = 0;
  Vec7 q_end = Vec7::Zero();
};

Observed run(const std::string& method, double velocity_feedforward = 0.0) {
  model::RigidArmPlant plant(model::panda_parameters(), model::RigidArmPlantConfig{}, kQ0);
  model::AnalyticPandaModel model, scratch;
  control::FunctionStiffnessProfile profile([](const control::StiffnessInput&) { return control::Vec6::Constant(150.0); });
  catcher::PipelineConfig pc;
  pc.method = catcher::parse_method(method);
  pc.vic_profile = &profile;
  pc.hqp.velocity_feedforward = velocity_feedforward;
  model.update(kQ0, Vec7::Zero());
  const Eigen::Vector3d basket = model.catch_position();
  pc.catching.unobserved_position = basket;
  catcher::CatchingPipeline p(pc, model, &scratch);

  Observed o;
  // An ideal F/T sensor under the basket (impact_detector.hpp's model): F_s = m_b (a - g) - F_obj,
  // a = finite difference of the catching point's velocity.
  const double m_b = control::ImpactDetectorConfig{}.payload_mass_kg;
  Eigen::Vector3d v_prev = Eigen::Vector3d::Zero();
  for (int k = 0; k < 600; ++k) {
    const double t = 0.001 * k;
    if (t >= kRelease && k % 2 == 0) {
      const double dt = t - kRelease;
      p.add_measurement({t, Eigen::Vector3d(basket.x(), basket.y(), kZ0 - 0.5 * kG * dt * dt)});
    }
    catcher::RobotInput in;
    in.t_s = t;
    in.q = plant.q();
    in.dq = plant.dq();
    const Eigen::Vector3d v = plant.model().catch_velocity().head<3>();
    in.force_world_N = m_b * ((v - v_prev) / 0.001 - Eigen::Vector3d(0.0, 0.0, -kG));
    v_prev = v;
    if (o.impact_active(t)) in.force_world_N.z() += 10.0;  // F_obj = 10 N down
    {
      test::AllocationScope scope;
      p.tick(in);
      o.tick_allocations += scope.count();
    }
    const catcher::PipelineState& s = p.state();
    if (std::isnan(o.t_impact) && !(s.has_prediction && s.t_s >= s.prediction.t_c)) {
      o.vz_at_tc = plant.model().catch_velocity()(2);
      o.z_at_tc = plant.model().catch_position().z();
      o.zd_tc = s.reference.x_d.z();
      o.vzd_at_tc = s.reference.xdot_d.z();
      o.first_order_lag += 0.001 * (-s.reference.xdot_d.z() - s.reference.K_p(2) * o.first_order_lag);
    }
    o.record(s);
    plant.step(s.tau, 0.001);
  }
  o.q_end = plant.q();
  return o;
}

// Ballistic truth of the virtual ball: t_c where its centre passes the catch plane + radius.
double ballistic_tc() { return kRelease + std::sqrt(2.0 * (kZ0 - (0.35 + 0.031)) / kG); }

TEST(PipelineRigidArm, VicStartsPostCatchAtTheEndOfTheEstimatedTrajectory) {
  const Observed o = run("VM-VIC");
  ASSERT_TRUE(std::isfinite(o.t_c));
  EXPECT_NEAR(o.t_c, ballistic_tc(), 0.005);
  EXPECT_FALSE(o.poc_by_force);
  EXPECT_NEAR(o.t_poc, o.t_c, 1.5e-3);
  EXPECT_TRUE(std::isnan(o.t_hold));
  EXPECT_LT(o.zd_before_impact, o.zd_at_tc - 0.01);  // the reference keeps moving down into POC
  EXPECT_LT(o.kp_before_impact, 0.5 * control::kKH);  // the learned profile before any contact
  EXPECT_EQ(o.tick_allocations, 0u);
}

// With the CLIK's velocity feed-forward (the configs' controller.velocity_feedforward: 1) the rigid
// arm is at the catching height at t_c, moving down; eq:min_kyn_clik as printed (f = 0) trails the
// reference as the first-order loop e' = xdot_d - K_p e (K_p = K_H = 45 1/s; xdot_d / K_p at a
// constant speed), integrated here over the planned reference.
TEST(PipelineRigidArm, VelocityMatchingMeetsTheBallMovingDownAtTheCatchPoint) {
  const Observed o = run("VM-KH", 1.0);
  // The ball arrives at 2.38 m/s; the planner matches up to its 1 m/s limit (sec:exp:robotparams).
  EXPECT_LT(o.vz_at_tc, -0.5);
  EXPECT_GT(o.vz_at_tc, -1.05);
  EXPECT_NEAR(o.z_at_tc, 0.35, 0.005);
  EXPECT_NEAR(o.z_at_tc, o.zd_tc, 0.003);
  EXPECT_EQ(o.tick_allocations, 0u);
  const Observed lit = run("VM-KH", 0.0);
  ASSERT_LT(lit.vzd_at_tc, -0.5);
  EXPECT_NEAR(lit.z_at_tc - lit.zd_tc, lit.first_order_lag, 0.003);
  EXPECT_GT(lit.z_at_tc - lit.zd_tc, 0.01);
  std::printf("[rigid-arm] t_c: z - z_d = %.4f m (f = 1), %.4f m (f = 0; first-order CLIK loop %.4f m, "
              "steady xdot_d / K_p %.4f m)\n", o.z_at_tc - o.zd_tc, lit.z_at_tc - lit.zd_tc,
              lit.first_order_lag, -lit.vzd_at_tc / control::kKH);
}

class HoldUntilImpactRigidArm : public ::testing::TestWithParam<const char*> {};

TEST_P(HoldUntilImpactRigidArm, HoldsPreviousPositionWithZeroVelocityThenStartsPocAtTheImpact) {
  const std::string method = GetParam();
  const Observed o = run(method);
  ASSERT_TRUE(std::isfinite(o.t_c)) << method;
  EXPECT_NEAR(o.t_hold, o.t_c, 1.5e-3) << method;
  EXPECT_EQ(o.max_vd_in_hold, 0.0) << method;
  EXPECT_NEAR(o.zd_before_impact, o.zd_at_tc, 1e-12) << method;
  EXPECT_FALSE(o.replanned_in_hold) << method;
  EXPECT_TRUE(o.poc_by_force) << method;
  EXPECT_GT(o.t_poc, o.t_c + 0.039) << method;
  const bool level = method.size() > 4 && (method.substr(method.size() - 4) == "-DIM" || method.substr(method.size() - 4) == "-RMM");
  EXPECT_EQ(o.level_on_before_impact, level) << method;
  EXPECT_FALSE(o.level_on_after_impact) << method;
  const bool sic = method.rfind("VM-SIC", 0) == 0;
  const double kp_before = method.find("KL") != std::string::npos ? control::kKL : control::kKH;
  EXPECT_DOUBLE_EQ(o.kp_before_impact, kp_before) << method;
  EXPECT_DOUBLE_EQ(o.kp_after_impact, sic ? control::kKL : kp_before) << method;
  EXPECT_EQ(o.tick_allocations, 0u) << method;
}

INSTANTIATE_TEST_SUITE_P(Methods, HoldUntilImpactRigidArm, ::testing::Values("VM-KL", "VM-KH", "VM-SIC", "FP-KL", "FP-KH", "VM-KH-RMM", "VM-SIC-DIM"));

TEST(PipelineRigidArm, Deterministic) {
  const Observed a = run("VM-SIC-DIM"), b = run("VM-SIC-DIM");
  EXPECT_EQ(a.q_end, b.q_end);
  EXPECT_EQ(a.t_poc, b.t_poc);
}

}  // namespace
