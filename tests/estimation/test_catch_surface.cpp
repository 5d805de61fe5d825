// The catching surface (CatchConfig::surface_top_m, issue 18): a throw whose descending path
// crosses the catching plane outside the workspace box is caught higher up its path, at the
// latest time it is inside the box. The capture radius (CatchConfig::capture_radius_m): a
// crossing just outside the box is caught by the box's nearest point. Truth: the closed-form flight of ballistic_truth.hpp.
#include "imacatch/estimation/catch_prediction.hpp"
#include "ballistic_truth.hpp"

#include <gtest/gtest.h>

namespace imacatch::estimation {
namespace {

constexpr double kRate = 500.0;
constexpr double kRadius = 0.031;

// A 3-D filter fed 0.3 s of noisy measurements of b (from b.t0 = 0).
KalmanFilter3D tracked(const test::Ballistic& b, unsigned seed) {
  KalmanFilter3D kf = make_filter_3d(b.p0, Eigen::Vector3d::Zero());
  test::NoisySensor sensor(seed, 0.002);
  for (int k = 0; k < 150; ++k) kf.update(k / kRate, sensor.measure(b, k / kRate));
  return kf;
}

// Lateral throw towards +x: crosses z = 0.35 + r at x ~ 0.85, beyond the box's 0.75.
test::Ballistic outward_throw() { return {Eigen::Vector3d(0.55, -1.3, 0.3), Eigen::Vector3d(0.44, 1.57, 3.43)}; }

CatchConfig surface(double top) {
  CatchConfig c;
  c.workspace_min = Eigen::Vector3d(0.25, -0.65, 0.2);
  c.workspace_max = Eigen::Vector3d(0.75, 0.65, 0.9);
  c.surface_top_m = top;
  return c;
}

TEST(CatchSurface, AThrowLeavingTheBoxIsCaughtAtItsEdge) {
  const test::Ballistic b = outward_throw();
  ASSERT_GT(b.position(b.crossing_time(0.35 + kRadius)).x(), 0.80);  // the plane crossing is outside
  const KalmanFilter3D kf = tracked(b, 3);
  EXPECT_EQ(predict_catch(kf, kf.time(), surface(0.0)).status, CatchStatus::outside_workspace);
  const CatchPrediction cp = predict_catch(kf, kf.time(), surface(0.9));
  ASSERT_EQ(cp.status, CatchStatus::ok);
  EXPECT_TRUE(cp.raised);
  // Truth: the time the ball reaches x = 0.75, descending.
  const double t_edge = (0.75 - b.p0.x()) / b.v0.x();
  ASSERT_LT(b.velocity(t_edge).z(), 0.0);
  EXPECT_NEAR(cp.t_c, t_edge, 0.01);
  EXPECT_NEAR(cp.position.x(), 0.75, 1e-9);  // on the box's edge (the estimate's own crossing)
  EXPECT_NEAR(cp.position.y(), b.position(t_edge).y(), 0.01);
  EXPECT_NEAR(cp.position.z(), b.position(t_edge).z() - kRadius, 0.01);
  EXPECT_NEAR(cp.ball_position.z() - cp.position.z(), kRadius, 1e-12);
  EXPECT_GT(cp.position.z(), 0.35);
  EXPECT_NEAR(cp.velocity.z(), b.velocity(t_edge).z(), 0.05);
}

TEST(CatchSurface, NotAboveItsTop) {
  const test::Ballistic b = outward_throw();
  const double t_edge = (0.75 - b.p0.x()) / b.v0.x();
  const double z_edge = b.position(t_edge).z() - kRadius;  // basket height at the edge
  const KalmanFilter3D kf = tracked(b, 4);
  EXPECT_EQ(predict_catch(kf, kf.time(), surface(z_edge - 0.05)).status, CatchStatus::outside_workspace);
  EXPECT_EQ(predict_catch(kf, kf.time(), surface(z_edge + 0.05)).status, CatchStatus::ok);
}

TEST(CatchSurface, OnlyOnTheDescendingBranch) {
  // Inside the box only while rising (x leaves 0.75 before the apex): no catch.
  const test::Ballistic b{Eigen::Vector3d(0.6, -1.3, 0.3), Eigen::Vector3d(1.2, 1.57, 3.43)};
  ASSERT_LT((0.75 - b.p0.x()) / b.v0.x(), b.v0.z() / b.g);
  const KalmanFilter3D kf = tracked(b, 5);
  EXPECT_EQ(predict_catch(kf, kf.time(), surface(0.9)).status, CatchStatus::outside_workspace);
}

TEST(CatchSurface, APlaneCrossingInsideTheBoxIsUnchanged) {
  const test::Ballistic b{Eigen::Vector3d(0.45, -1.3, 0.3), Eigen::Vector3d(0.1, 1.57, 3.43)};
  const KalmanFilter3D kf = tracked(b, 6);
  const CatchPrediction off = predict_catch(kf, kf.time(), surface(0.0));
  const CatchPrediction on = predict_catch(kf, kf.time(), surface(0.8));
  ASSERT_EQ(off.status, CatchStatus::ok);
  EXPECT_FALSE(on.raised);
  EXPECT_EQ(on.t_c, off.t_c);
  EXPECT_EQ(on.position, off.position);
  EXPECT_EQ(on.velocity, off.velocity);
  EXPECT_EQ(on.covariance, off.covariance);
  EXPECT_EQ(on.position.z(), 0.35);
}

// The capture radius: the basket is a 0.3 m plate. A throw towards the base, crossing the plane
// at x = 0.20 m (0.05 m outside the box's x >= 0.25 m), truth from the closed-form flight.
test::Ballistic inward_throw() { return {Eigen::Vector3d(0.45, -1.3, 0.3), Eigen::Vector3d(-0.3676, 1.57, 3.43)}; }

CatchConfig capture(double radius) {
  CatchConfig c = surface(0.0);
  c.capture_radius_m = radius;
  return c;
}

TEST(CatchCapture, ACrossingJustOutsideTheBoxIsCaughtByTheNearestPoint) {
  const test::Ballistic b = inward_throw();
  const double t_cross = b.crossing_time(0.35 + kRadius);
  const Eigen::Vector3d cross = b.position(t_cross);
  ASSERT_NEAR(cross.x(), 0.20, 0.002);
  const KalmanFilter3D kf = tracked(b, 7);
  EXPECT_EQ(predict_catch(kf, kf.time(), capture(0.0)).status, CatchStatus::outside_workspace);  // the paper
  const CatchPrediction cp = predict_catch(kf, kf.time(), capture(0.088));
  ASSERT_EQ(cp.status, CatchStatus::ok);
  EXPECT_EQ(cp.position.x(), 0.25);                       // the box's nearest point
  EXPECT_NEAR(cp.position.y(), cross.y(), 0.01);          // y inside the box: unchanged
  EXPECT_EQ(cp.position.y(), cp.ball_position.y());
  EXPECT_EQ(cp.position.z(), 0.35);
  EXPECT_NEAR(cp.ball_position.x(), cross.x(), 0.01);     // the ball's own crossing is kept
  EXPECT_NEAR(cp.capture_offset_m, 0.25 - cross.x(), 0.01);
  EXPECT_NEAR(cp.capture_offset_m, cp.position.x() - cp.ball_position.x(), 1e-15);
  EXPECT_NEAR(cp.t_c, t_cross, 0.01);                     // the same plane crossing
  EXPECT_NEAR(cp.velocity.x(), b.v0.x(), 0.05);
}

TEST(CatchCapture, NotBeyondTheRadius) {
  const test::Ballistic b = inward_throw();  // 0.05 m outside
  const KalmanFilter3D kf = tracked(b, 8);
  EXPECT_EQ(predict_catch(kf, kf.time(), capture(0.03)).status, CatchStatus::outside_workspace);
  EXPECT_EQ(predict_catch(kf, kf.time(), capture(0.07)).status, CatchStatus::ok);
  // A corner: 0.05 m outside in x and 0.05 m in y is 0.071 m away.
  CatchConfig c = capture(0.065);
  const CatchPrediction inside_y = predict_catch(kf, kf.time(), c);
  ASSERT_EQ(inside_y.status, CatchStatus::ok);
  c.workspace_max.y() = inside_y.ball_position.y() - 0.05;
  EXPECT_EQ(predict_catch(kf, kf.time(), c).status, CatchStatus::outside_workspace);
  c.capture_radius_m = 0.075;
  const CatchPrediction corner = predict_catch(kf, kf.time(), c);
  ASSERT_EQ(corner.status, CatchStatus::ok);
  EXPECT_NEAR(corner.capture_offset_m, std::hypot(0.25 - corner.ball_position.x(), 0.05), 1e-12);
}

TEST(CatchCapture, InsideTheBoxNothingChanges) {
  const test::Ballistic b{Eigen::Vector3d(0.45, -1.3, 0.3), Eigen::Vector3d(0.1, 1.57, 3.43)};
  const KalmanFilter3D kf = tracked(b, 9);
  const CatchPrediction off = predict_catch(kf, kf.time(), capture(0.0));
  const CatchPrediction on = predict_catch(kf, kf.time(), capture(0.088));
  ASSERT_EQ(on.status, CatchStatus::ok);
  EXPECT_EQ(on.capture_offset_m, 0.0);
  EXPECT_EQ(on.position, off.position);
  EXPECT_EQ(on.t_c, off.t_c);
}

TEST(CatchCapture, TheReachRadiusPullsAFarCrossingRadiallyIn) {
  // Lateral throw outwards: crosses the plane at x ~ 0.73, y ~ -0.23 (0.77 m from the base's z
  // axis), inside the box. Reach 0.71 m: the catching point is the reach circle's point on the
  // crossing's azimuth, (0.77 - 0.71) m from the ball's crossing.
  const test::Ballistic b{Eigen::Vector3d(0.45, -1.3, 0.3), Eigen::Vector3d(0.41, 1.57, 3.43)};
  const Eigen::Vector3d cross = b.position(b.crossing_time(0.35 + kRadius));
  const double r_cross = cross.head<2>().norm();
  ASSERT_GT(r_cross, 0.76);
  ASSERT_LT(cross.x(), 0.75);
  const KalmanFilter3D kf = tracked(b, 10);
  CatchConfig c = capture(0.088);
  EXPECT_EQ(predict_catch(kf, kf.time(), c).capture_offset_m, 0.0);  // no reach limit: inside the box
  c.reach_radius_m = 0.71;
  const CatchPrediction cp = predict_catch(kf, kf.time(), c);
  ASSERT_EQ(cp.status, CatchStatus::ok);
  EXPECT_NEAR(cp.position.head<2>().norm(), 0.71, 1e-12);
  const double az_ball = std::atan2(cp.ball_position.y(), cp.ball_position.x());
  EXPECT_NEAR(std::atan2(cp.position.y(), cp.position.x()), az_ball, 1e-12);  // radially in
  EXPECT_NEAR(cp.capture_offset_m, cp.ball_position.head<2>().norm() - 0.71, 1e-12);
  EXPECT_NEAR(cp.capture_offset_m, r_cross - 0.71, 0.01);
  c.reach_radius_m = 0.66;  // 0.11 m in: beyond the capture radius
  EXPECT_EQ(predict_catch(kf, kf.time(), c).status, CatchStatus::outside_workspace);
}

}  // namespace
}  // namespace imacatch::estimation
