// The lab's physics (issue 13) against independent truths: the F/T anti-alias filter's step
// response (continuous closed form), the contact duration of the compliant ball/basket contact
// (closed-form linear spring-damper), a filtered pulse's sampled peak independent of the sampling
// phase, the basket geometry keys, and the pose capacity LP against an independent formulation.
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "imacatch/control/joint_limits.hpp"
#include "imacatch/model/mujoco_robot_model.hpp"
#include "imacatch/sim/pose_capacity.hpp"
#include "imacatch/sim/sensor_filter.hpp"
#include "imacatch/sim/testbed.hpp"
#include "test_paths.hpp"

namespace {

using imacatch::sim::LowPass6;
using imacatch::sim::LowPassConfig;
using imacatch::sim::Testbed;
using imacatch::sim::TestbedConfig;
using imacatch::sim::Vec7;

TestbedConfig base_config() {
  TestbedConfig c;
  c.model_file = (imacatch::test::model_dir() / "panda_basket.xml").string();
  return c;
}

// Step response of w^2 / (s^2 + 2 zeta w s + w^2), zeta < 1.
double second_order_step(double t, double w, double zeta) {
  const double wd = w * std::sqrt(1.0 - zeta * zeta);
  return 1.0 - std::exp(-zeta * w * t) * (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t));
}

TEST(SensorFilter, StepResponseMatchesTheContinuousClosedForm) {
  for (double zeta : {0.3, 0.7071}) {
    const double fc = 100.0, h = 0.00025, w = 2.0 * M_PI * fc;
    LowPass6 f(LowPassConfig{2, fc, zeta}, h);
    f.reset(LowPass6::Vec6::Zero());
    LowPass6::Vec6 u = LowPass6::Vec6::Constant(2.0);
    double worst = 0.0;
    for (int k = 1; k <= 400; ++k) {
      const double y = f.update(u)(3);
      worst = std::max(worst, std::abs(y - 2.0 * second_order_step(k * h, w, zeta)));
    }
    EXPECT_LT(worst, 1e-9) << "zeta " << zeta;
  }
  // First order: 1 - exp(-w t).
  LowPass6 g(LowPassConfig{1, 50.0, 0.7}, 0.001);
  g.reset(LowPass6::Vec6::Zero());
  for (int k = 1; k <= 50; ++k) {
    const double y = g.update(LowPass6::Vec6::Ones())(0);
    ASSERT_NEAR(y, 1.0 - std::exp(-2.0 * M_PI * 50.0 * k * 0.001), 1e-12);
  }
  EXPECT_THROW(LowPass6(LowPassConfig{3, 10.0, 0.7}, 0.001), std::invalid_argument);
  EXPECT_THROW(LowPass6(LowPassConfig{2, -1.0, 0.7}, 0.001), std::invalid_argument);
}

// Ball dropped on the braked basket; returns the first contact's duration (s, geometric contact
// seen at the 1 kHz ticks) and the sampled 1 kHz peak of |F_z| of the F/T reading.
struct Drop {
  double contact_s = 0.0, impact_speed = 0.0, peak_N = 0.0;
};
Drop drop_on_braked_basket(TestbedConfig c, double height, double phase_s) {
  c.ball.position_m = Eigen::Vector3d(0.45, 0.0, 0.47 + 0.0128 + c.ball.radius_m + height);
  c.ball.release_time_s = 0.005 + phase_s;
  c.safety.enabled = false;
  Testbed tb(c);
  tb.engage_brakes("fixed plate");
  const double f0 = tb.measure().force_world_N.z();
  Drop d;
  bool touching = false, done = false;
  double t_on = 0.0;
  Eigen::Vector3d v_prev = Eigen::Vector3d::Zero();
  for (int k = 0; k < 400; ++k) {  // through the first contact and the filter's response to it
    tb.step(tb.robot_model().gravity());
    const auto t = tb.truth();
    if (t.in_contact && !touching) {
      touching = true;
      t_on = t.t_s;
      d.impact_speed = std::abs(v_prev.z());
    } else if (!t.in_contact && touching && !done) {
      d.contact_s = t.t_s - t_on;
      done = true;
    }
    v_prev = t.ball_vel_mps;
    d.peak_N = std::max(d.peak_N, std::abs(tb.measure().force_world_N.z() - f0));
  }
  return d;
}

// Closed-form linear spring-damper contact (MuJoCo's direct solref: the penetration follows
// x'' = -k x - b x' in contact; the contact force m (k x + b x' + g) >= 0 opens it, then the ball
// flies, x'' = g inward, until x = 0). Returns the geometric contact duration.
double closed_form_contact(double k, double b, double v0, double g) {
  const double w = std::sqrt(k), sig = 0.5 * b, wd = std::sqrt(w * w - sig * sig);
  const auto x = [&](double t) { return v0 / wd * std::exp(-sig * t) * std::sin(wd * t); };
  const auto xd = [&](double t) { return v0 / wd * std::exp(-sig * t) * (wd * std::cos(wd * t) - sig * std::sin(wd * t)); };
  const auto f = [&](double t) { return k * x(t) + b * xd(t) + g; };
  double lo = 0.5 * M_PI / wd, hi = M_PI / wd;  // f > 0 at the deepest point, < 0 by x = 0
  for (int i = 0; i < 100; ++i) (f(0.5 * (lo + hi)) > 0.0 ? lo : hi) = 0.5 * (lo + hi);
  const double to = lo, xo = x(to), vo = xd(to);  // vo < 0: separating
  // x(tau) = xo + vo tau + g tau^2 / 2 = 0, smallest positive root.
  const double tau = (-vo - std::sqrt(vo * vo - 2.0 * g * xo)) / g;
  return to + tau;
}

TEST(LabContact, ContactDurationMatchesTheClosedFormSpringDamper) {
  for (double k : {4500.0, 20000.0}) {
    TestbedConfig c = base_config();
    c.ball.contact_stiffness = k;
    c.ball.restitution = 0.5;
    const Drop d = drop_on_braked_basket(c, 0.2, 0.0);
    const auto sr = imacatch::sim::restitution_solref(0.5, k);
    const double expect = closed_form_contact(k, -sr[1], d.impact_speed, 9.81);
    std::printf("k %.0f: contact %.1f ms (closed form %.1f ms, half period %.1f ms), impact %.3f m/s\n", k, 1e3 * d.contact_s,
                1e3 * expect, 1e3 * M_PI / std::sqrt(k), d.impact_speed);
    EXPECT_NEAR(d.contact_s, expect, 0.04 * expect + 0.0015);
  }
}

TEST(LabContact, FilteredPeakDoesNotDependOnTheSamplingPhase) {
  // A stiff contact (k = 1e6: a ~3 ms pulse) read at 1 kHz: without the anti-alias filter the
  // sampled peak depends on where the samples fall; behind a 2nd-order filter run at the
  // physics rate the output is smooth, and a sample at most 0.5 ms from its peak reads at least
  // cos(2 pi f_c 0.5 ms) of it (the filter's slowest mode): the spread is bounded by that.
  const auto spread = [](int order, double fc) {
    TestbedConfig c = base_config();
    c.ft.anti_alias = LowPassConfig{order, fc, 0.7071};
    double lo = 1e9, hi = 0.0;
    for (double phase : {0.0, 0.00025, 0.0005, 0.00075}) {
      const double p = drop_on_braked_basket(c, 0.2, phase).peak_N;
      lo = std::min(lo, p);
      hi = std::max(hi, p);
    }
    return (hi - lo) / hi;
  };
  const double raw = spread(0, 0.0);
  EXPECT_GT(raw, 0.05);
  for (double fc : {30.0, 100.0}) {
    const double filtered = spread(2, fc), bound = 1.0 - std::cos(M_PI * fc * 0.001) + 0.005;
    std::printf("sampled peak spread over 4 phases: raw %.1f %%, %g Hz filter %.2f %% (bound %.2f %%)\n", 100 * raw, fc,
                100 * filtered, 100 * bound);
    EXPECT_LT(filtered, bound) << fc << " Hz";
  }
}

TEST(LabBasket, RimHeightAndSizeKeysReshapeTheBasket) {
  TestbedConfig c = base_config();
  c.basket.half_size_m = 0.15;
  c.basket.rim_height_m = 0.03;
  Testbed tb(c);
  const mjModel* m = tb.model();
  const int plate = mj_name2id(m, mjOBJ_GEOM, "basket_plate"), rim = mj_name2id(m, mjOBJ_GEOM, "basket_rim_px");
  EXPECT_DOUBLE_EQ(m->geom_size[3 * plate], 0.15);
  EXPECT_DOUBLE_EQ(m->geom_size[3 * rim + 2], 0.015);
  // The rim's top is 3 cm above the plate's top face.
  EXPECT_NEAR(m->geom_pos[3 * rim + 2] + m->geom_size[3 * rim + 2] - (m->geom_pos[3 * plate + 2] + m->geom_size[3 * plate + 2]),
              0.03, 1e-12);
  EXPECT_NEAR(m->geom_pos[3 * rim], 0.15 - m->geom_size[3 * rim], 1e-12);
  c.basket.half_size_m = 0.01;  // smaller than the ball
  EXPECT_THROW(Testbed bad(c), std::invalid_argument);
}

// Independent oracle for the speed capacity: the brute-force primal. For a fixed null-space
// coordinate alpha the largest s is a closed-form min over the joints; maximise over a fine
// alpha grid (a different formulation than the vertex enumeration).
double brute_force_capacity(const imacatch::control::Jacobian& J, const Eigen::Vector3d& d, const Vec7& b) {
  Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
  rhs.head<3>() = d.normalized();
  const Eigen::FullPivLU<Eigen::Matrix<double, 6, 7>> lu(J);
  const Vec7 p = J.transpose() * (J * J.transpose()).ldlt().solve(rhs);
  const Vec7 n = lu.kernel().col(0).normalized();
  double best = -1e9;
  const double amax = 4.0 * b.maxCoeff();
  for (int i = 0; i <= 400000; ++i) {
    const double a = -amax + 2.0 * amax * i / 400000.0;
    double s = 1e9;
    bool ok = true;
    for (int j = 0; j < 7 && ok; ++j) {
      // |s p_j + a n_j| <= b_j  ->  bounds on s
      const double lo = -b(j) - a * n(j), hi = b(j) - a * n(j);
      if (std::abs(p(j)) < 1e-15) {
        ok = lo <= 0.0 && 0.0 <= hi;
        continue;
      }
      s = std::min(s, p(j) > 0 ? hi / p(j) : lo / p(j));
      if ((p(j) > 0 ? lo / p(j) : hi / p(j)) > s) ok = false;
    }
    if (ok) best = std::max(best, s);
  }
  return best;
}

TEST(PoseCapacity, SpeedCapacityMatchesAnIndependentFormulation) {
  Testbed tb(base_config());
  imacatch::model::MujocoRobotModel rm(tb.model());
  const auto lim = imacatch::sim::panda_limits();
  std::mt19937 rng(3);
  std::vector<Vec7> poses{tb.config().q0};
  for (int k = 0; k < 3; ++k) {
    Vec7 q;
    for (int i = 0; i < 7; ++i) q(i) = std::uniform_real_distribution<double>(lim.q_min(i) + 0.3, lim.q_max(i) - 0.3)(rng);
    poses.push_back(q);
  }
  for (const auto& q : poses) {
    rm.update(q, Vec7::Zero());
    for (const Eigen::Vector3d& d : {Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 0.44, -0.9), Eigen::Vector3d(1, 0, 0)}) {
      const auto c = imacatch::sim::speed_capacity(rm.jacobian(), d, lim.dq_max);
      ASSERT_FALSE(c.singular);
      const double oracle = brute_force_capacity(rm.jacobian(), d, lim.dq_max);
      EXPECT_NEAR(c.value, oracle, 1e-4 * std::max(1.0, oracle));
      EXPECT_GE(c.value, oracle - 1e-9);  // the grid can only under-estimate the optimum
      // The LP's joint velocities realise s d with the orientation held, inside the box.
      Eigen::Matrix<double, 6, 1> want = Eigen::Matrix<double, 6, 1>::Zero();
      want.head<3>() = c.value * d.normalized();
      EXPECT_LT((rm.jacobian() * c.joint - want).norm(), 1e-9);
      EXPECT_TRUE(((c.joint.cwiseAbs() - lim.dq_max).array() <= 1e-9).all());
    }
  }
}

TEST(PoseCapacity, ReachRadiusIsWhereTheMarginCriterionFails) {
  // sim::reach_radius along azimuth -20 deg from throw-3d's start pose, at the catch and POC-end
  // heights with the criterion's margins: the poses it returns are horizontal-basket poses at the
  // radius (forward kinematics) meeting every margin; 2 mm further out (continued from them) a
  // margin fails or no pose exists. The margins against their closed form.
  TestbedConfig cfg = base_config();
  cfg.q0 << -1.754404, 0.995841, 1.165251, -1.806890, 2.100256, 1.105038, -1.677807;
  Testbed tb(cfg);
  imacatch::model::MujocoRobotModel rm(tb.model());
  const auto lim = imacatch::sim::panda_limits();
  Vec7 at_catch, at_rest;
  imacatch::control::JointLimitsConfig box;
  imacatch::sim::reach_margins(box, at_catch, at_rest);
  EXPECT_NEAR(at_catch(1), 0.05 + (0.8 * 2.175) * (0.8 * 2.175) / (2.0 * 7.5), 1e-12);  // joint 2
  EXPECT_NEAR(at_catch(6), 0.05 + (0.8 * 2.61) * (0.8 * 2.61) / (2.0 * 20.0), 1e-12);
  EXPECT_EQ(at_rest, Vec7::Constant(0.05));
  imacatch::sim::ReachQuery rq;
  rq.azimuth_rad = -20.0 * M_PI / 180.0;
  rq.heights = {0.35, 0.26};
  rq.required = {at_catch, at_rest};
  const imacatch::sim::ReachResult r = imacatch::sim::reach_radius(rm, lim, cfg.q0, rq);
  ASSERT_TRUE(r.found);
  EXPECT_GT(r.radius_m, 0.6);
  EXPECT_LT(r.radius_m, 0.9);
  auto meets = [&](const Vec7& q, const Vec7& req) {
    for (int i = 0; i < 7; ++i)
      if (std::min(q(i) - lim.q_min(i), lim.q_max(i) - q(i)) < req(i)) return false;
    return true;
  };
  for (std::size_t k = 0; k < 2; ++k) {
    rm.update(r.q[k], Vec7::Zero());
    const Eigen::Vector3d want(r.radius_m * std::cos(rq.azimuth_rad), r.radius_m * std::sin(rq.azimuth_rad), rq.heights[k]);
    EXPECT_LT((rm.catch_position() - want).norm(), 1e-8);
    EXPECT_GT(rm.catch_rotation().col(2).z(), 1.0 - 1e-9);  // horizontal basket
    EXPECT_TRUE(meets(r.q[k], rq.required[k])) << "height " << k;
  }
  bool beyond_ok = true;
  for (std::size_t k = 0; k < 2; ++k) {
    Vec7 q = r.q[k];
    const double rr = r.radius_m + 0.002;
    const Eigen::Vector3d target(rr * std::cos(rq.azimuth_rad), rr * std::sin(rq.azimuth_rad), rq.heights[k]);
    if (!imacatch::sim::solve_basket_pose(rm, lim, target, q) || !meets(q, rq.required[k])) beyond_ok = false;
  }
  EXPECT_FALSE(beyond_ok);
}

TEST(PoseCapacity, TwoVariableLpOnAKnownPolygon) {
  // max s: s + a <= 2, s - a <= 1, -s <= 0 -> s = 1.5 at a = 0.5.
  const auto r = imacatch::sim::maximize_s({{1, 1, 2}, {1, -1, 1}, {-1, 0, 0}});
  ASSERT_TRUE(r.feasible);
  EXPECT_NEAR(r.s, 1.5, 1e-12);
  EXPECT_NEAR(r.alpha, 0.5, 1e-12);
  EXPECT_FALSE(imacatch::sim::maximize_s({{1, 0, -1}, {-1, 0, -1}, {0, 1, 1}, {0, -1, 1}}).feasible);  // s <= -1 and s >= 1
}

}  // namespace
