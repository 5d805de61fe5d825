// The catching surface (CatchConfig::surface_top_m, issue 18): a throw whose descending path
// crosses the catching plane outside the workspace box is caught higher up its path, at the
// latest time it is inside the box. Truth: the closed-form flight of ballistic_truth.hpp.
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

}  // namespace
}  // namespace imacatch::estimation
