// The aimed throw (thrower.hpp) against an independent truth: the release state integrated
// numerically under gravity (small explicit steps, no closed form) crosses the catching plane at
// the drawn target, after the predicted flight time, with the drawn apex; the per-seed draws
// cover and respect their ranges; the nominal throw is the ranges' middle.
#include "imacatch/experiment/thrower.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace {

using namespace imacatch::experiment;

constexpr double kG = 9.81, kRadius = 0.031;

ThrowerScenario paper_like() {
  ThrowerScenario t;
  t.enabled = true;
  return t;
}

// Semi-implicit Euler at 10 us until the centre comes down through z_plane; returns the crossing
// point (interpolated), its time and the highest z reached.
struct Flight {
  Eigen::Vector3d crossing;
  double t, apex_z;
};
Flight integrate(const ThrowRelease& r, double z_plane) {
  Eigen::Vector3d p = r.position_m, v = r.velocity_mps;
  const double h = 1e-5;
  double t = 0.0, apex = p.z();
  for (int i = 0; i < 1000000; ++i) {
    const Eigen::Vector3d p0 = p;
    v.z() -= kG * h;
    p += h * v;
    t += h;
    apex = std::max(apex, p.z());
    if (v.z() < 0.0 && p.z() <= z_plane) {
      const double f = (p0.z() - z_plane) / (p0.z() - p.z());
      return {p0 + f * (p - p0), t - h + f * h, apex};
    }
  }
  return {Eigen::Vector3d::Constant(NAN), NAN, apex};
}

}  // namespace

TEST(Thrower, TheReleaseStateLandsOnTheDrawnTarget) {
  const ThrowerScenario t = paper_like();
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const ThrowDraw d = draw_throw(t, seed);
    const ThrowRelease r = aimed_throw(t, d, kRadius, kG);
    const Flight f = integrate(r, t.aim_m.z() + kRadius);
    EXPECT_LT((f.crossing - r.target_m).norm(), 1e-4) << "seed " << seed;
    EXPECT_NEAR(f.t, r.flight_time_s, 1e-4) << "seed " << seed;
    EXPECT_NEAR(f.apex_z - r.position_m.z(), d.apex_m, 1e-4) << "seed " << seed;
    // The target is the aim point moved `lateral` across and `along` along the throw.
    const double b = t.bearing_deg * M_PI / 180.0;
    const Eigen::Vector2d off = r.target_m.head<2>() - t.aim_m.head<2>();
    EXPECT_NEAR(off.dot(Eigen::Vector2d(-std::sin(b), std::cos(b))), d.lateral_m, 1e-12);
    EXPECT_NEAR(off.dot(Eigen::Vector2d(std::cos(b), std::sin(b))), -d.along_m, 1e-12);
    // The release point is `distance` from the aim point along the bearing, at the drawn height.
    EXPECT_NEAR((r.position_m.head<2>() - t.aim_m.head<2>()).norm(), d.distance_m, 1e-12);
    EXPECT_DOUBLE_EQ(r.position_m.z(), d.release_height_m);
  }
}

// distance_from = base: the thrower stands `distance` from the robot's base (the world z axis),
// on the bearing line beyond the aim point; the ball still lands on the drawn target.
TEST(Thrower, FromTheBaseTheReleaseIsTheDrawnDistanceFromTheRobot) {
  ThrowerScenario t = paper_like();
  t.distance_from = ThrowerScenario::From::base;
  const double b = t.bearing_deg * M_PI / 180.0;
  const Eigen::Vector2d out(std::cos(b), std::sin(b));
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const ThrowDraw d = draw_throw(t, seed);
    const ThrowRelease r = aimed_throw(t, d, kRadius, kG);
    EXPECT_NEAR(r.position_m.head<2>().norm(), d.distance_m, 1e-12) << "seed " << seed;
    const Eigen::Vector2d rel = r.position_m.head<2>() - t.aim_m.head<2>();
    EXPECT_NEAR(rel.normalized().dot(out), 1.0, 1e-12);  // on the bearing, beyond the aim
    // The default aim (0.5, -0.3) lies almost on the radial line of bearing -31 deg: the thrower
    // is the aim's 0.583 m from the base nearer than with distance_from = aim.
    EXPECT_NEAR(rel.norm(), d.distance_m - t.aim_m.head<2>().norm(), 1e-3);
    const Flight f = integrate(r, t.aim_m.z() + kRadius);
    EXPECT_LT((f.crossing - r.target_m).norm(), 1e-4) << "seed " << seed;
  }
  // A distance shorter than the aim's from the base has no thrower beyond the aim point.
  EXPECT_TRUE(std::isnan(offset_along_bearing(t, 0.3)));
  t.distance_from = ThrowerScenario::From::aim;
  EXPECT_EQ(offset_along_bearing(t, 0.3), 0.3);
}

// The default releases (0.27-0.33 m) are below the catching plane (0.381 m): the ball rises
// through it and is aimed at its descending crossing; a high release (0.9-1.1 m, apex +0.1-0.4 m)
// lands there too.
TEST(Thrower, ReleasesBelowOrAboveThePlaneCrossItDescendingAtTheTarget) {
  for (bool high : {false, true}) {
    ThrowerScenario t = paper_like();
    if (high) {
      t.release_height_m = Eigen::Vector2d(0.9, 1.1);
      t.apex_above_release_m = Eigen::Vector2d(0.1, 0.4);
    }
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      const ThrowDraw d = draw_throw(t, seed);
      const ThrowRelease r = aimed_throw(t, d, kRadius, kG);
      EXPECT_EQ(r.position_m.z() < t.aim_m.z() + kRadius, !high);
      const Flight f = integrate(r, t.aim_m.z() + kRadius);
      EXPECT_LT((f.crossing - r.target_m).norm(), 1e-4) << "seed " << seed;
      EXPECT_NEAR(f.t, r.flight_time_s, 1e-4) << "seed " << seed;
      EXPECT_NEAR(f.apex_z - r.position_m.z(), d.apex_m, 1e-4) << "seed " << seed;
    }
  }
}

TEST(Thrower, DrawsCoverTheirRangesAndRepeatPerSeed) {
  const ThrowerScenario t = paper_like();
  double dmin = 1e9, dmax = -1e9, lmin = 1e9, lmax = -1e9, amin = 1e9, amax = -1e9;
  for (std::uint64_t seed = 1; seed <= 2000; ++seed) {
    const ThrowDraw d = draw_throw(t, seed);
    dmin = std::min(dmin, d.distance_m), dmax = std::max(dmax, d.distance_m);
    lmin = std::min(lmin, d.lateral_m), lmax = std::max(lmax, d.lateral_m);
    amin = std::min(amin, d.apex_m), amax = std::max(amax, d.apex_m);
    ASSERT_GE(d.release_height_m, t.release_height_m(0));
    ASSERT_LE(d.release_height_m, t.release_height_m(1));
    ASSERT_LE(std::abs(d.along_m), t.along_m);
  }
  EXPECT_GE(dmin, 1.5);
  EXPECT_LE(dmax, 2.5);
  EXPECT_LT(dmin, 1.51);  // 2000 uniform draws reach within 1 % of both ends
  EXPECT_GT(dmax, 2.49);
  EXPECT_GE(lmin, -0.3);
  EXPECT_LE(lmax, 0.3);
  EXPECT_LT(lmin, -0.29);
  EXPECT_GT(lmax, 0.29);
  EXPECT_GE(amin, 0.55);
  EXPECT_LE(amax, 0.65);
  const ThrowDraw a = draw_throw(t, 7), b = draw_throw(t, 7), c = draw_throw(t, 8);
  EXPECT_EQ(a.distance_m, b.distance_m);
  EXPECT_EQ(a.lateral_m, b.lateral_m);
  EXPECT_NE(a.distance_m, c.distance_m);
  ThrowerScenario nominal = t;
  nominal.draw = false;
  const ThrowDraw n = draw_throw(nominal, 7);
  EXPECT_DOUBLE_EQ(n.distance_m, 2.0);
  EXPECT_DOUBLE_EQ(n.release_height_m, 0.30);
  EXPECT_DOUBLE_EQ(n.apex_m, 0.60);
  EXPECT_EQ(n.lateral_m, 0.0);
  EXPECT_EQ(n.along_m, 0.0);
}
