// Testbed against independent truths: statics (weights), ballistics (apex heights), the libfranka
// safety rules, and the robot's own external-torque estimate. Numbers in comments were measured
// with the default configuration (0.25 ms physics step, k = 1e6, e = 0.6).
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "imacatch/control/joint_impedance.hpp"
#include "imacatch/sim/testbed.hpp"
#include "test_paths.hpp"

namespace {

using imacatch::sim::StepStatus;
using imacatch::sim::Testbed;
using imacatch::sim::TestbedConfig;
using imacatch::sim::Vec7;

constexpr double kG = 9.81;
constexpr double kBasketBelowSensor = 0.42415;  // 0.3783 basket + half of the 0.0917 kg Mini45

TestbedConfig base_config() {
  TestbedConfig c;
  c.model_file = (imacatch::test::model_dir() / "panda_basket.xml").string();
  return c;
}

// Ball out of the way: resting on the floor far from the robot.
TestbedConfig no_ball_config() {
  TestbedConfig c = base_config();
  c.ball.position_m = Eigen::Vector3d(-1.0, -1.0, 0.031);
  return c;
}

// The controller side of the loop: its own robot model + joint impedance holding q_star.
struct Holder {
  explicit Holder(const Testbed& tb) : model(tb.model()), ji(imacatch::control::JointImpedanceConfig{}) {}
  const Vec7& command(const Testbed& tb, const Vec7& q_star) {
    const auto& m = tb.measure();
    model.update(m.q, m.dq);
    return ji.compute(model, m.q, m.dq, q_star, Vec7::Zero());
  }
  imacatch::model::MujocoRobotModel model;
  imacatch::control::JointImpedance ji;
};

TEST(Testbed, Q0PutsTheHorizontalBasketAtTheStartPoint) {
  Testbed tb(no_ball_config());
  const auto t = tb.truth();
  EXPECT_LT((t.catch_pos_m - Eigen::Vector3d(0.45, 0.0, 0.47)).norm(), 1e-5);
  const Eigen::Vector3d normal = t.catch_quat.toRotationMatrix().col(2);
  EXPECT_GT(normal.z(), 1.0 - 1e-10);  // basket normal = world +z
  const Vec7& q0 = tb.config().q0;
  const mjModel* m = tb.model();
  for (int i = 0; i < 7; ++i) {
    EXPECT_GT(q0(i) - m->jnt_range[2 * i], 0.6) << "joint " << i + 1;
    EXPECT_GT(m->jnt_range[2 * i + 1] - q0(i), 0.6) << "joint " << i + 1;
  }
  // Room below: the same orientation is reachable at z = 0.35 (catch) and 0.22 (0.13 lower)
  // along a continuous path (damped least squares from q0), with margins and no singularity.
  imacatch::model::MujocoRobotModel rm(m);
  Vec7 q = q0;
  for (double z = 0.47; z >= 0.2199; z -= 0.01) {
    for (int it = 0; it < 100; ++it) {
      rm.update(q, Vec7::Zero());
      Eigen::Matrix<double, 6, 1> e;
      e.head<3>() = Eigen::Vector3d(0.45, 0.0, z) - rm.catch_position();
      const Eigen::Matrix3d r = rm.catch_rotation();
      const Eigen::AngleAxisd aa(t.catch_quat.toRotationMatrix() * r.transpose());
      e.tail<3>() = aa.angle() * aa.axis();
      const auto& j = rm.jacobian();
      const Eigen::Matrix<double, 6, 6> jjt = j * j.transpose() + 1e-8 * Eigen::Matrix<double, 6, 6>::Identity();
      q += j.transpose() * jjt.ldlt().solve(e);
    }
    rm.update(q, Vec7::Zero());
    ASSERT_LT((rm.catch_position() - Eigen::Vector3d(0.45, 0.0, z)).norm(), 1e-9) << "z = " << z;
    const auto& j = rm.jacobian();
    const double manip = std::sqrt((j * j.transpose()).determinant());
    EXPECT_GT(manip, 0.03) << "z = " << z;
    for (int i = 0; i < 7; ++i) {
      EXPECT_GT(q(i) - m->jnt_range[2 * i], 0.3) << "joint " << i + 1 << " z = " << z;
      EXPECT_GT(m->jnt_range[2 * i + 1] - q(i), 0.3) << "joint " << i + 1 << " z = " << z;
    }
  }
}

TEST(Testbed, HoldsPoseWithin1mmFor2sAndSafetyStaysQuiet) {
  Testbed tb(no_ball_config());
  Holder h(tb);
  const Eigen::Vector3d p0 = tb.truth().catch_pos_m;
  double max_err = 0.0;
  for (int k = 0; k < 2000; ++k) {
    ASSERT_EQ(tb.step(h.command(tb, tb.config().q0)), StepStatus::ok) << tb.safety().reason << tb.sim_error();
    max_err = std::max(max_err, (tb.truth().catch_pos_m - p0).norm());
  }
  EXPECT_LT(max_err, 1e-3);
  EXPECT_FALSE(tb.safety().locked);
  // Statics: link-side torque = gravity torque of arm + end effector, no external torque.
  const auto& m = tb.measure();
  EXPECT_LT((m.tau_J - tb.robot_model().gravity()).norm(), 1e-3);
  EXPECT_LT(m.tau_ext_hat.norm(), 1e-3);
  std::printf("hold: max catch-point error over 2 s: %.3g m\n", max_err);
}

TEST(Testbed, HoldsPoseWithin1mmWithTheBallSettlingInTheBasket) {
  TestbedConfig c = base_config();
  c.ball.position_m = Eigen::Vector3d(0.45, 0.0, 0.47 + c.ball.radius_m + 0.002);
  Testbed tb(c);
  Holder h(tb);
  const Eigen::Vector3d p0 = tb.truth().catch_pos_m;
  double max_err = 0.0;
  for (int k = 0; k < 2000; ++k) {
    ASSERT_EQ(tb.step(h.command(tb, c.q0)), StepStatus::ok) << tb.safety().reason << tb.sim_error();
    max_err = std::max(max_err, (tb.truth().catch_pos_m - p0).norm());
  }
  EXPECT_LT(max_err, 1e-3);
  EXPECT_TRUE(tb.truth().in_contact);
  std::printf("hold with the ball settling from 2 mm: max catch-point error %.3g m\n", max_err);
}

TEST(Testbed, GazFrictionActsBeforeTheTorqueSensors) {
  // With the optional Gaz 2019 friction the same torque step accelerates joint 6 less, and the
  // robot's link-side external-torque estimate still reads (almost) nothing: friction is on the
  // motor side of the torque sensor.
  double dq6[2] = {0.0, 0.0};
  for (int f = 0; f < 2; ++f) {
    TestbedConfig c = no_ball_config();
    c.gaz_friction = f == 1;
    Testbed tb(c);
    Holder h(tb);
    for (int k = 0; k < 20; ++k) {
      Vec7 tau = h.command(tb, c.q0);
      tau(5) = tb.robot_model().gravity()(5) + 10.0;
      ASSERT_EQ(tb.step(tau), StepStatus::ok) << tb.safety().reason;
      EXPECT_LT(tb.measure().tau_ext_hat.cwiseAbs().maxCoeff(), 0.5);
    }
    dq6[f] = tb.measure().dq(5);
  }
  EXPECT_GT(dq6[0], 0.1);
  EXPECT_LT(dq6[1], dq6[0]);
}

TEST(Testbed, ExternalTorqueEstimateIsAFirstOrderResponseToAKnownForce) {
  // A constant 5 N push down on the basket (MuJoCo xfrc_applied at the basket's COM) from t = 0:
  // the momentum observer must approach J^T [F; (p_com - p_catch) x F] like 1 - exp(-K_O t).
  TestbedConfig c = no_ball_config();
  Testbed tb(c);
  Holder h(tb);
  auto* d = const_cast<mjData*>(tb.data());
  const int basket = mj_name2id(tb.model(), mjOBJ_BODY, "basket");
  const Eigen::Vector3d f(0.0, 0.0, -5.0);
  for (int k = 0; k < 3; ++k) d->xfrc_applied[6 * basket + k] = f(k);
  const Eigen::Vector3d p_com(d->xipos[3 * basket], d->xipos[3 * basket + 1], d->xipos[3 * basket + 2]);
  Eigen::Matrix<double, 6, 1> w;
  w << f, (p_com - tb.truth().catch_pos_m).cross(f);
  const Vec7 tau_ext = tb.robot_model().jacobian().transpose() * w;
  const double ko = c.safety.observer_gain_per_s;
  for (int k = 1; k <= 300; ++k) {
    ASSERT_EQ(tb.step(h.command(tb, c.q0)), StepStatus::ok) << tb.safety().reason;
    if (k == 10 || k == 300) {
      const double expected = 1.0 - std::exp(-ko * 0.001 * k);
      const Vec7 r = tb.measure().tau_ext_hat;
      EXPECT_LT((r - expected * tau_ext).norm(), 0.03 * tau_ext.norm()) << "t = " << 0.001 * k << " s: " << r.transpose()
                                                                      << " vs " << (expected * tau_ext).transpose();
    }
  }
  EXPECT_NEAR(tb.measure().wrench_ext_hat(2), -5.0, 0.1);
}

TEST(Testbed, LinkSideTorqueIsMotorTorqueMinusRotorInertiaAndFriction) {
  // The testbed's tau_J = cdof . cfrc_int (torque transmitted to the link) equals, away from the
  // joint limits, the motor torque minus armature * qacc minus damping * qvel (the motor side).
  Testbed tb(no_ball_config());
  const mjModel* m = tb.model();
  mjData* d = mj_makeData(m);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    for (int i = 0; i < 7; ++i) {
      d->qpos[i] = tb.config().q0(i) + 0.3 * u(rng);
      d->qvel[i] = u(rng);
      d->ctrl[i] = 5.0 * u(rng);
    }
    mj_forward(m, d);
    for (int i = 0; i < 7; ++i) {
      double t = 0.0;
      for (int k = 0; k < 6; ++k) t += d->cdof[6 * i + k] * d->cfrc_int[6 * m->dof_bodyid[i] + k];
      EXPECT_NEAR(t, d->ctrl[i] - m->dof_armature[i] * d->qacc[i] - m->dof_damping[i] * d->qvel[i], 1e-8);
    }
  }
  mj_deleteData(d);
}

TEST(Testbed, BadAccelerationFailsTheTrial) {
  Testbed tb(no_ball_config());
  // Corrupt the plant (negative rotor inertia -> indefinite M) to provoke MuJoCo's bad-qacc path.
  auto* m = const_cast<mjModel*>(tb.model());
  for (int i = 0; i < 7; ++i) m->dof_armature[i] = -50.0;
  StepStatus s = StepStatus::ok;
  for (int k = 0; k < 200 && s == StepStatus::ok; ++k) s = tb.step(tb.robot_model().gravity() + Vec7::Constant(1.0));
  EXPECT_EQ(s, StepStatus::sim_error);
  EXPECT_FALSE(tb.sim_error().empty());
  std::printf("sim_error: %s\n", tb.sim_error().c_str());
  EXPECT_EQ(tb.step(Vec7::Zero()), StepStatus::sim_error);  // stays failed until reset
}

TEST(Testbed, ForceSensorReadsBasketThenBasketPlusBallWeight) {
  TestbedConfig c = base_config();
  c.ball.position_m = Eigen::Vector3d(0.45, 0.0, 0.47 + 0.031 + 0.002);  // 2 mm above the plate
  c.ball.release_time_s = 0.5;
  Testbed tb(c);
  Holder h(tb);
  for (int k = 0; k < 400; ++k) ASSERT_EQ(tb.step(h.command(tb, c.q0)), StepStatus::ok);
  const double w_basket = kBasketBelowSensor * kG;
  EXPECT_NEAR(tb.measure().force_world_N.z(), w_basket, 0.01 * w_basket);
  EXPECT_LT(tb.measure().force_world_N.head<2>().norm(), 0.01 * w_basket);
  EXPECT_NEAR(tb.measure().force_sensor_N.norm(), w_basket, 0.01 * w_basket);
  for (int k = 0; k < 1500; ++k) ASSERT_EQ(tb.step(h.command(tb, c.q0)), StepStatus::ok) << tb.safety().reason;
  ASSERT_TRUE(tb.truth().in_contact);
  const double w_total = (kBasketBelowSensor + c.ball.mass_kg) * kG;
  EXPECT_NEAR(tb.measure().force_world_N.z(), w_total, 0.01 * w_total);
  // The robot's estimate sees the ball (not part of its configured load) as an external force.
  EXPECT_NEAR(tb.measure().wrench_ext_hat(2), -c.ball.mass_kg * kG, 0.05 * c.ball.mass_kg * kG);
}

TEST(Testbed, ForceSensorTorqueOfAnOffCentreBall) {
  // Ball resting 3 cm off the basket centre (world +x): the sensor (robot side on basket, torque
  // about its measuring point) reads r x (0, 0, m g) = (0, -0.03 m g, 0) on top of the basket's
  // own (on-axis, zero) torque.
  TestbedConfig c = base_config();
  c.ball.position_m = Eigen::Vector3d(0.48, 0.0, 0.47 + c.ball.radius_m + 0.001);
  Testbed tb(c);
  Holder h(tb);
  for (int k = 0; k < 1000; ++k) ASSERT_EQ(tb.step(h.command(tb, c.q0)), StepStatus::ok) << tb.safety().reason;
  ASSERT_TRUE(tb.truth().in_contact);
  const double dx = tb.truth().ball_pos_m.x() - tb.truth().catch_pos_m.x();
  EXPECT_NEAR(dx, 0.03, 1e-3);  // the ball stays put on the horizontal plate
  const double ty = -dx * c.ball.mass_kg * kG;
  EXPECT_NEAR(tb.measure().torque_world_Nm.y(), ty, 0.02 * std::abs(ty));
  EXPECT_LT(std::abs(tb.measure().torque_world_Nm.x()), 0.02 * std::abs(ty));
  EXPECT_NEAR(tb.measure().torque_sensor_Nm.norm(), std::abs(ty), 0.02 * std::abs(ty));
}

double measured_restitution(double e) {
  TestbedConfig c = base_config();
  const double drop = 0.2;
  c.ball.position_m = Eigen::Vector3d(0.45, 0.0, 0.47 + c.ball.radius_m + drop);
  c.ball.restitution = e;
  Testbed tb(c);
  tb.engage_brakes("fixed plate");  // the braked arm: the basket is a fixed plate
  const double z_touch = tb.truth().catch_pos_m.z() + c.ball.radius_m;
  bool bounced = false;
  double apex = -1.0;
  for (int k = 0; k < 600; ++k) {
    tb.step(tb.robot_model().gravity());
    const auto t = tb.truth();
    if (t.in_contact) bounced = true;
    if (bounced && !t.in_contact) apex = std::max(apex, t.ball_pos_m.z());
    if (bounced && t.ball_vel_mps.z() < 0.0 && apex > 0.0) break;
  }
  return std::sqrt((apex - z_touch) / drop);
}

TEST(Testbed, BallOnFixedPlateReturnsConfiguredRestitution) {
  for (double e : {0.3, 0.6, 0.8}) {
    const double em = measured_restitution(e);
    std::printf("restitution configured %.2f measured %.4f (apex heights, 0.2 m drop)\n", e, em);
    EXPECT_NEAR(em, e, 0.05);
  }
}

TEST(Testbed, RestitutionSolrefInvertsTheUnilateralContact) {
  for (double e : {0.2, 0.5, 0.6, 0.9}) {
    const auto sr = imacatch::sim::restitution_solref(e, 1e6);
    EXPECT_EQ(sr[0], -1e6);
    const double zeta = -sr[1] / (2.0 * 1000.0);
    EXPECT_NEAR(imacatch::sim::unilateral_restitution(zeta), e, 1e-6);
  }
  EXPECT_NEAR(imacatch::sim::unilateral_restitution(0.0), 1.0, 1e-6);
  EXPECT_THROW(imacatch::sim::restitution_solref(1.2, 1e6), std::invalid_argument);
}

TEST(Testbed, RateLimitTripsOnlyWithoutLibfrankaRateLimiting) {
  for (bool limit_rate : {false, true}) {
    TestbedConfig c = no_ball_config();
    c.safety.limit_rate = limit_rate;
    c.safety.command_cutoff_hz = 0.0;
    Testbed tb(c);
    Holder h(tb);
    for (int k = 0; k < 50; ++k) ASSERT_EQ(tb.step(h.command(tb, c.q0)), StepStatus::ok);
    Vec7 tau = h.command(tb, c.q0);
    tau(0) += 5.0;  // 5 Nm step in 1 ms = 5000 Nm/s > 1000 Nm/s
    const StepStatus s = tb.step(tau);
    if (!limit_rate) {
      EXPECT_EQ(s, StepStatus::safety_lock);
      EXPECT_EQ(tb.safety().reason.rfind("controller_torque_discontinuity: joint 1", 0), 0u) << tb.safety().reason;
    } else {
      EXPECT_EQ(s, StepStatus::ok) << tb.safety().reason;
      EXPECT_NEAR(tb.truth().tau_applied_Nm(0) - tau(0), -4.0, 1e-6);  // clipped to 1 Nm per ms
    }
  }
}

TEST(Testbed, TorqueBeyondLimit) {
  // (a) With lock_on_commanded_torque_limit, a command above 12 Nm on joint 6 locks as soon as
  // libfranka's rate limiter lets it pass 12 Nm.
  {
    TestbedConfig c = no_ball_config();
    c.safety.lock_on_commanded_torque_limit = true;
    Testbed tb(c);
    Holder h(tb);
    StepStatus s = StepStatus::ok;
    for (int k = 0; k < 100 && s == StepStatus::ok; ++k) {
      Vec7 tau = h.command(tb, c.q0);
      tau(5) = 30.0;
      s = tb.step(tau);
    }
    EXPECT_EQ(s, StepStatus::safety_lock);
    EXPECT_EQ(tb.safety().reason.rfind("commanded_torque_limit: joint 6", 0), 0u) << tb.safety().reason;
  }
  // (b) Default (the real robot's behaviour as modelled): the motor saturates at 12 Nm, the
  // wrist accelerates, and the robot stops on a velocity rule. Observed: the end effector's
  // angular speed passes 2.5 rad/s before joint 6 passes 2.61 rad/s.
  {
    TestbedConfig c = no_ball_config();
    Testbed tb(c);
    Holder h(tb);
    StepStatus s = StepStatus::ok;
    for (int k = 0; k < 500 && s == StepStatus::ok; ++k) {
      Vec7 tau = h.command(tb, c.q0);
      tau(5) = 30.0;
      s = tb.step(tau);
      EXPECT_LE(std::abs(tb.truth().tau_applied_Nm(5)), 12.0);
      // Free motion: the robot's own estimate sees no external torque.
      if (s == StepStatus::ok) {
        EXPECT_LT(tb.measure().tau_ext_hat.cwiseAbs().maxCoeff(), 0.5) << tb.time();
      }
    }
    EXPECT_EQ(s, StepStatus::safety_lock);
    std::printf("torque step beyond the limit, default safety: %s at t = %.3f s\n", tb.safety().reason.c_str(), tb.safety().t_lock_s);
    EXPECT_NE(tb.safety().reason.find("velocity_violation"), std::string::npos) << tb.safety().reason;
    // Locked: the arm stays where it stopped.
    const Vec7 q_lock = tb.measure().q;
    for (int k = 0; k < 100; ++k) EXPECT_EQ(tb.step(Vec7::Zero()), StepStatus::safety_lock);
    EXPECT_LT((tb.measure().q - q_lock).norm(), 1e-12);
  }
  // (c) tau_j_range_violation: the mechanism, with a limit below joint 2's gravity torque.
  {
    TestbedConfig c = no_ball_config();
    c.safety.tau_max_Nm(1) = 5.0;
    Testbed tb(c);
    Holder h(tb);
    EXPECT_EQ(tb.step(h.command(tb, c.q0)), StepStatus::safety_lock);
    EXPECT_EQ(tb.safety().reason.rfind("tau_j_range_violation: joint 2", 0), 0u) << tb.safety().reason;
  }
}

TEST(Testbed, BallDroppedOnHeldBasket) {
  // The ball falls 0.2 m (1.98 m/s at contact) onto the basket held at q0 by the joint impedance.
  // What happens is recorded, not tuned. Measured (default config, observer K_O = 100 1/s):
  // raw F/T peak ~157 N, the robot's Cartesian external-force estimate passes 20 N in z a few ms
  // after the impact and the cartesian_reflex locks the robot; the joint estimates stay below
  // 20 Nm. With K_O = 25 1/s nothing trips; see the printout for the sensitivity.
  for (double ko : {25.0, 100.0, 400.0, 0.0}) {
    TestbedConfig c = base_config();
    c.ball.position_m = Eigen::Vector3d(0.45, 0.0, 0.47 + c.ball.radius_m + 0.2);
    c.ball.release_time_s = 0.1;
    c.safety.observer_gain_per_s = ko > 0.0 ? ko : 100.0;
    c.safety.enabled = ko > 0.0;  // last run: safety off, to see the deflection of the hold
    Testbed tb(c);
    const Eigen::Vector3d p0 = tb.truth().catch_pos_m;
    double max_dev = 0.0;
    Holder h(tb);
    double peak_f = 0.0, peak_ext_f = 0.0, peak_tau_j5 = 0.0;
    Vec7 peak_ext = Vec7::Zero();
    StepStatus s = StepStatus::ok;
    for (int k = 0; k < 800; ++k) {
      s = tb.step(h.command(tb, c.q0));
      ASSERT_NE(s, StepStatus::sim_error) << tb.sim_error();
      const auto& m = tb.measure();
      peak_f = std::max(peak_f, m.force_world_N.norm());
      peak_ext = peak_ext.cwiseMax(m.tau_ext_hat.cwiseAbs());
      peak_ext_f = std::max(peak_ext_f, m.wrench_ext_hat.head<3>().norm());
      peak_tau_j5 = std::max(peak_tau_j5, std::abs(m.tau_J(4)));
      max_dev = std::max(max_dev, (tb.truth().catch_pos_m - p0).norm());
    }
    std::printf("drop 0.2 m, K_O %.0f: F/T peak %.1f N (1 kHz), raw %.1f N; |tau_ext_hat| max per joint %.2f %.2f %.2f %.2f %.2f %.2f %.2f Nm; "
                "|F_ext_hat| max %.1f N; |tau_J5| max %.2f Nm; max catch-point deviation %.2f mm; safety: %s\n",
                c.safety.enabled ? ko : -1.0, peak_f, tb.peak_raw_force_N(), peak_ext(0), peak_ext(1), peak_ext(2), peak_ext(3), peak_ext(4), peak_ext(5),
                peak_ext(6), peak_ext_f, peak_tau_j5, 1e3 * max_dev, tb.safety().locked ? tb.safety().reason.c_str() : "no lock");
    EXPECT_GT(tb.peak_raw_force_N(), 100.0);
    if (ko == 0.0) {
      EXPECT_FALSE(tb.safety().locked);
    }
    if (ko == 100.0) {
      EXPECT_TRUE(tb.safety().locked);
      EXPECT_EQ(tb.safety().reason.rfind("cartesian_reflex: Fz", 0), 0u) << tb.safety().reason;
    }
  }
}

TEST(Testbed, ForceSensorNoiseAndLowPassFollowTheirStatistics) {
  TestbedConfig c = no_ball_config();
  c.safety.enabled = false;
  c.ft.noise_force_N = 0.5;
  c.ft.seed = 7;
  Testbed tb(c);
  tb.engage_brakes("static");
  const int n = 4000;
  double sum = 0.0, sum2 = 0.0;
  for (int k = 0; k < n; ++k) {
    tb.step(Vec7::Zero());
    const double x = tb.measure().force_sensor_N.x();
    sum += x;
    sum2 += x * x;
  }
  const double sd = std::sqrt(sum2 / n - (sum / n) * (sum / n));
  EXPECT_NEAR(sd, 0.5, 0.05);
  // Low-pass y += a (x - y): stationary variance ratio a / (2 - a).
  c.ft.bandwidth_hz = 50.0;
  Testbed tf(c);
  tf.engage_brakes("static");
  sum = sum2 = 0.0;
  for (int k = 0; k < n; ++k) {
    tf.step(Vec7::Zero());
    const double x = tf.measure().force_sensor_N.x();
    if (k < 100) continue;
    sum += x;
    sum2 += x * x;
  }
  const double m = n - 100;
  const double sdf = std::sqrt(sum2 / m - (sum / m) * (sum / m));
  const double a = 1.0 - std::exp(-2.0 * 3.14159265358979 * 50.0 * 0.001);
  EXPECT_NEAR(sdf, 0.5 * std::sqrt(a / (2.0 - a)), 0.1 * 0.5 * std::sqrt(a / (2.0 - a)));
}

TEST(Testbed, ResetReproducesTheTrial) {
  TestbedConfig c = base_config();
  c.ft.noise_force_N = 0.1;
  Testbed tb(c);
  Holder h(tb);
  auto run = [&] {
    for (int k = 0; k < 300; ++k) tb.step(h.command(tb, c.q0));
    return std::make_pair(tb.truth().ball_pos_m, tb.measure().force_world_N);
  };
  const auto a = run();
  tb.reset();
  const auto b = run();
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second, b.second);
}

TEST(Testbed, BadInputGivesClearErrors) {
  TestbedConfig c = base_config();
  c.model_file = "/nonexistent/panda.xml";
  try {
    Testbed tb(c);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/panda.xml"), std::string::npos);
  }
  c = base_config();
  c.ball.restitution = 1.5;
  try {
    Testbed tb(c);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ball.restitution"), std::string::npos);
  }
  c = base_config();
  c.control_dt_s = 0.0013;
  EXPECT_THROW(Testbed tb(c), std::invalid_argument);
  c = base_config();
  c.physics_dt_s = 0.0003;  // 1 ms is not a multiple of it
  EXPECT_THROW(Testbed tb(c), std::invalid_argument);
  c = base_config();
  c.physics_dt_s = 0.002;  // sqrt(k) dt = 2 > 1: contact not resolved
  c.control_dt_s = 0.002;
  EXPECT_THROW(Testbed tb(c), std::invalid_argument);
  c = base_config();
  c.q0(3) = 0.5;  // joint 4 range is [-3.0718, -0.0698]
  try {
    Testbed tb(c);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("joint 4"), std::string::npos) << e.what();
  }
  // A non-finite command locks the robot (libfranka rejects NaN torques) instead of corrupting it.
  Testbed tb(base_config());
  Vec7 bad = Vec7::Zero();
  bad(2) = std::nan("");
  EXPECT_EQ(tb.step(bad), StepStatus::safety_lock);
  EXPECT_EQ(tb.safety().reason.rfind("invalid_command", 0), 0u);
}

TEST(Testbed, StepAllocatesNothingThroughImpactAndLock) {
  TestbedConfig c = base_config();
  c.ball.position_m = Eigen::Vector3d(0.45, 0.0, 0.47 + c.ball.radius_m + 0.2);
  c.ft.noise_force_N = 0.1;
  c.ft.bandwidth_hz = 200.0;
  Testbed tb(c);
  Holder h(tb);
  tb.step(h.command(tb, c.q0));
  std::size_t allocations = 0;
  {
    imacatch::test::AllocationScope scope;
    for (int k = 0; k < 600; ++k) {
      const Vec7& tau = h.command(tb, c.q0);
      tb.step(tau);
      (void)tb.truth();
    }
    allocations = scope.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(tb.truth().ball_pos_m.z() < 0.55);  // the ball did reach the basket
}

}  // namespace
