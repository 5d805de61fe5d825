// POC planner (sec:poc_online): eq:final_point, the cubic's boundary conditions, its acceleration.
#include "imacatch/planning/poc_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace {

using imacatch::planning::PocPlanner;
using imacatch::planning::PocPlannerConfig;
using Eigen::Vector3d;

TEST(PocPlanner, FinalPointIsDLimAlongTheCatchVelocity) {
  // 1-D drop: straight down by d_lim.
  const Vector3d xc(0.45, 0.0, 0.35);
  EXPECT_NEAR((PocPlanner::final_point(xc, Vector3d(0, 0, -1.0), 0.13) - Vector3d(0.45, 0, 0.22)).norm(), 0.0, 1e-15);
  // Oblique: by hand from eq:final_point, v = (0, 0.6, -0.8): d_z = 0.09 * -0.8 = -0.072,
  // d_xy = sqrt(0.09^2 - 0.072^2) = 0.054, all of it along +y.
  const Vector3d xf = PocPlanner::final_point(xc, Vector3d(0, 0.6, -0.8), 0.09);
  EXPECT_NEAR(xf.x(), 0.45, 1e-15);
  EXPECT_NEAR(xf.y(), 0.054, 1e-12);
  EXPECT_NEAR(xf.z(), 0.35 - 0.072, 1e-12);
  // Random directions: |x_f - x_c| = d_lim and parallel to v.
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 1);
  for (int i = 0; i < 100; ++i) {
    const Vector3d v(n(rng), n(rng), n(rng));
    const Vector3d d = PocPlanner::final_point(xc, v, 0.13) - xc;
    EXPECT_NEAR(d.norm(), 0.13, 1e-12);
    EXPECT_NEAR(d.normalized().dot(v.normalized()), 1.0, 1e-12);
  }
  EXPECT_EQ(PocPlanner::final_point(xc, Vector3d::Zero(), 0.13), xc);
}

TEST(PocPlanner, CubicIsContinuousAtTheSwitchAndEndsAtRest) {
  PocPlannerConfig c;
  PocPlanner p(c);
  const Vector3d xc(0.4, 0.1, 0.36), vc(0.2, 0.5, -1.1);
  const double t0 = 0.31;
  p.start(t0, xc, vc);
  const auto s0 = p.sample(t0);
  EXPECT_NEAR((s0.x - xc).norm(), 0.0, 1e-15);
  EXPECT_NEAR((s0.v - vc).norm(), 0.0, 1e-15);
  const auto sT = p.sample(t0 + c.t_poc_s);
  EXPECT_NEAR((sT.x - p.final_point()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(sT.v.norm(), 0.0, 1e-12);
  const auto after = p.sample(t0 + 1.0);
  EXPECT_EQ(after.x, p.final_point());
  EXPECT_EQ(after.v, Vector3d::Zero());
  EXPECT_EQ(p.sample(t0 - 0.1).x, xc);  // before the switch: the catch point
  // Velocity and acceleration are the derivatives of position (central differences).
  for (double tau : {0.01, 0.05, 0.1, 0.17}) {
    const double h = 1e-6, t = t0 + tau;
    const Vector3d v_fd = (p.sample(t + h).x - p.sample(t - h).x) / (2 * h);
    const Vector3d a_fd = (p.sample(t + h).v - p.sample(t - h).v) / (2 * h);
    EXPECT_NEAR((v_fd - p.sample(t).v).norm(), 0.0, 1e-8);
    EXPECT_NEAR((a_fd - p.sample(t).a).norm(), 0.0, 1e-6);
  }
  // Progress: 0 at the catch point, 1 at the end of the stroke.
  EXPECT_NEAR(p.progress(xc), 0.0, 1e-15);
  EXPECT_NEAR(p.progress(p.final_point()), 1.0, 1e-12);
}

double sampled_peak_acceleration(const PocPlanner& p) {
  double peak = 0.0;
  for (int k = 0; k <= 2000; ++k) peak = std::max(peak, p.sample(p.t0() + p.duration() * k / 2000.0).a.norm());
  return peak;
}

TEST(PocPlanner, PeakAccelerationAndMinimumDuration) {
  // The paper's 1-D numbers: v = 1 m/s (the planner's v_max), D = 0.13 m, T = 0.2 s. By hand:
  // p''(0) = (0.78 - 0.8)/0.04 = -0.5, p''(T) = (0.4 - 0.78)/0.04 = -9.5 m/s^2.
  EXPECT_NEAR(PocPlanner::peak_acceleration(0.13, 1.0, 0.2), 9.5, 1e-12);
  PocPlanner p({0.2, 0.13, 6.0, false});
  p.start(0.0, Vector3d(0.45, 0, 0.35), Vector3d(0, 0, -1.0));
  EXPECT_NEAR(sampled_peak_acceleration(p), 9.5, 1e-9);
  // The rule of the paper, T >= v / a_max = 0.167 s, is satisfied but does not bound the end
  // deceleration; min_duration gives the exact bound: 6 T^2 + 2 T - 0.78 = 0 -> T = 0.23046 s.
  EXPECT_GT(0.2, 1.0 / 6.0);
  const double T_min = PocPlanner::min_duration(0.13, 1.0, 6.0);
  EXPECT_NEAR(T_min, (-2.0 + std::sqrt(4.0 + 24.0 * 0.78)) / 12.0, 1e-12);
  EXPECT_NEAR(PocPlanner::peak_acceleration(0.13, 1.0, T_min), 6.0, 1e-9);
  // With stretching, every sampled acceleration respects a_max, for random catch states.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 50; ++i) {
    const Vector3d v(u(rng), u(rng), -std::abs(u(rng)) - 0.1);
    PocPlanner q({0.15, 0.09, 6.0, true});
    q.start(0.0, Vector3d(0.45, 0, 0.35), v);
    EXPECT_GE(q.duration(), 0.15);
    EXPECT_LE(sampled_peak_acceleration(q), 6.0 + 1e-9);
    EXPECT_NEAR(PocPlanner::peak_acceleration(0.09, v.norm(), q.duration()), sampled_peak_acceleration(q), 1e-6);
  }
}

TEST(PocPlanner, RejectsBadConfiguration) {
  EXPECT_THROW(PocPlanner({0.0, 0.13, 6.0, false}), std::invalid_argument);
  EXPECT_THROW(PocPlanner({0.2, -1.0, 6.0, false}), std::invalid_argument);
  EXPECT_THROW(PocPlanner({0.2, 0.13, std::nan(""), false}), std::invalid_argument);
}

}  // namespace
