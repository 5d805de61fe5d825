// The basket facing the ball (issue 18): the target orientation's normal is anti-parallel to the
// incoming velocity (or tilted at most max_tilt towards it), and the catching point keeps the
// ball's centre one radius above the tilted basket; the planner's orientation axes reach it.
#include "imacatch/error.hpp"
#include "imacatch/planning/catch_target.hpp"
#include "imacatch/planning/velocity_matching_planner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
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

TEST(FacingTarget, KeepsTheCaptureOffset) {
  // A captured crossing (estimation::CatchConfig::capture_radius_m): the catching point is the
  // box's nearest point, 0.05 m from the ball's crossing in x; the tilted basket keeps that offset.
  const Eigen::Vector3d v(-0.4, 1.5, -3.0);
  ie::CatchPrediction p = prediction(v);
  p.position.x() += 0.05;
  p.capture_offset_m = 0.05;
  const ip::CatchTarget t = ip::to_facing_catch_target(p, 0.7854, 0.031);
  const Eigen::Vector3d n = ip::basket_normal(t.orientation);
  const Eigen::Vector3d centred = p.ball_position - 0.031 * n;  // the basket under the ball
  EXPECT_NEAR(t.position.x() - centred.x(), 0.05, 1e-15);
  EXPECT_NEAR(t.position.y() - centred.y(), 0.0, 1e-15);
  EXPECT_NEAR(t.position.z() - centred.z(), 0.0, 1e-15);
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

// The per-axis box's corner against Franka's 1.7 m/s: three linear axes at 1 m/s reach sqrt(3) =
// 1.73 m/s; cap_corner_speed scales them to a corner of 0.9 * 1.7 = 1.53 m/s (0.883 m/s each), and
// a plan with those limits never exceeds 1.53 m/s in norm, while one or two axes are unchanged.
TEST(FacingTarget, CornerSpeedCapBoundsThePlansSpeedNorm) {
  ip::PlannerLimits one, two, three;
  ip::cap_corner_speed(one, 2, 1, 1.53);
  EXPECT_EQ(one.v_max(2), 1.0);
  ip::cap_corner_speed(two, 1, 2, 1.53);
  EXPECT_EQ(two.v_max(1), 1.0);
  EXPECT_EQ(two.v_max(2), 1.0);
  ip::cap_corner_speed(three, 0, 3, 1.53);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(three.v_max(a), 1.53 / std::sqrt(3.0), 1e-15);
  EXPECT_EQ(three.v_max(3), 2.5);  // the orientation axes are not touched
  EXPECT_THROW(ip::cap_corner_speed(three, 4, 3, 1.0), imacatch::ConfigError);
  EXPECT_THROW(ip::cap_corner_speed(three, 0, 3, 0.0), imacatch::ConfigError);

  // A lateral throw that needs speed on all three axes: uncapped, the plan's speed passes 1.7 m/s.
  auto peak_speed = [](const ip::PlannerLimits& limits) {
    ip::PlannerConfig c;
    c.limits = limits;
    ip::VelocityMatchingPlanner planner(c);
    ip::ReferenceState now;
    now.t = 0.0;
    now.x.head<3>() = Eigen::Vector3d(0.45, -0.45, 0.47);
    ie::CatchPrediction p = prediction({-2.5, 2.5, -2.5});
    p.t_c = 0.45;
    p.position = Eigen::Vector3d(0.15, -0.15, 0.30);
    const ip::CatchTarget t = ip::to_catch_target(p);
    EXPECT_NE(planner.plan(now, t), ip::PlanStatus::infeasible);
    const ip::Plan& plan = planner.current_plan();
    double peak = 0.0;
    for (int i = 0; i < plan.T; ++i) peak = std::max(peak, plan.v.col(i).head<3>().norm());
    return peak;
  };
  EXPECT_GT(peak_speed(ip::PlannerLimits{}), 1.7);
  EXPECT_LE(peak_speed(three), 1.53 + 1e-9);
}
