// The basket facing the ball (issue 18): the target orientation's normal is anti-parallel to the
// incoming velocity (or tilted at most max_tilt towards it), and the catching point keeps the
// ball's centre one radius above the tilted basket; the planner's orientation axes reach it.
#include "imacatch/planning/catch_target.hpp"
#include "imacatch/planning/velocity_matching_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ip = imacatch::planning;
namespace ie = imacatch::estimation;

namespace {

ie::CatchPrediction prediction(const Eigen::Vector3d& v) {
  ie::CatchPrediction p;
  p.status = ie::CatchStatus::ok;
  p.t_c = 0.5;
  p.ball_position = Eigen::Vector3d(0.45, -0.2, 0.381);
  p.position = Eigen::Vector3d(0.45, -0.2, 0.35);
  p.velocity = v;
  return p;
}

double angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::acos(a.normalized().dot(b.normalized())); }

}  // namespace

TEST(FacingTarget, NormalIsAntiParallelToTheIncomingVelocity) {
  const Eigen::Vector3d v(0.3, 1.5, -2.0);  // 38 degrees from the vertical
  const ip::CatchTarget t = ip::to_facing_catch_target(prediction(v), 1.0, 0.031);
  const Eigen::Vector3d n = ip::basket_normal(t.orientation);
  EXPECT_NEAR(angle(n, -v), 0.0, 1e-12);
  EXPECT_NEAR(t.orientation.z(), 0.0, 1e-15);  // the minimal rotation: about a horizontal axis
  // The ball's centre one radius above the basket along its normal.
  EXPECT_NEAR(((prediction(v).ball_position - t.position) - 0.031 * n).norm(), 0.0, 1e-15);
  EXPECT_EQ(t.velocity, v);  // the linear axes still match the ball's velocity
}

TEST(FacingTarget, TiltIsCappedTowardsTheIncomingDirection) {
  const Eigen::Vector3d v(0.0, 2.0, -1.0);  // 63 degrees from the vertical
  const double cap = 0.5;
  const ip::CatchTarget t = ip::to_facing_catch_target(prediction(v), cap, 0.031);
  const Eigen::Vector3d n = ip::basket_normal(t.orientation);
  EXPECT_NEAR(angle(n, Eigen::Vector3d::UnitZ()), cap, 1e-12);
  // Tilted towards -v: the normal lies in the plane of z and -v, on -v's side.
  EXPECT_NEAR(n.x(), 0.0, 1e-15);
  EXPECT_LT(n.y(), 0.0);
  EXPECT_NEAR(angle(n, -v), std::atan2(2.0, 1.0) - cap, 1e-12);
}

TEST(FacingTarget, AVerticalDropKeepsTheBasketHorizontal) {
  const ip::CatchTarget t = ip::to_facing_catch_target(prediction({0, 0, -2.4}), 0.8, 0.031);
  EXPECT_EQ(t.orientation, Eigen::Vector3d::Zero());
  EXPECT_EQ(t.position, prediction({0, 0, -2.4}).position);
  const ip::CatchTarget h = ip::to_catch_target(prediction({0.3, 1.5, -2.0}));
  EXPECT_FALSE(h.orientation.allFinite());  // the planner's own orientation_target
}

TEST(FacingTarget, ThePlannerReachesTheOrientationAtTheCatch) {
  ip::VelocityMatchingPlanner planner;
  ip::ReferenceState now;
  now.t = 0.0;
  now.x.head<3>() = Eigen::Vector3d(0.45, -0.45, 0.47);
  const ip::CatchTarget t = ip::to_facing_catch_target(prediction({0.3, 1.5, -2.0}), 1.0, 0.031);
  ASSERT_EQ(planner.plan(now, t), ip::PlanStatus::catch_plan);
  const ip::Plan& p = planner.current_plan();
  Eigen::Matrix<double, 6, 1> x = now.x;
  for (int i = 0; i < p.T; ++i) x += p.dt * p.v.col(i);  // the Euler positions (plan_types.hpp)
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(x(3 + a), t.orientation(a), 1e-9) << "axis " << a;
  // Zero terminal angular velocity up to the regulariser's pull, O(rho a_max dt_p) (plan_types.hpp):
  // 1e-5 * 25 rad/s^2 * 0.01 s = 2.5e-6 rad/s.
  const double pull = planner.config().rho * planner.config().limits.a_max(3) * planner.config().dt_p;
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(p.v(3 + a, p.T - 1), 0.0, 2.0 * pull) << "axis " << a;
}
