// Velocity-matching planner (eq:general_QP_formulation): constraints on the returned plan, Euler
// integral to the catch point, exact match when possible, the closed-form kinematic bound when not,
// fallbacks; FP planner.
#include "imacatch/planning/catch_height_selector.hpp"
#include "imacatch/planning/fixed_position_planner.hpp"
#include "imacatch/planning/kinematic_bound.hpp"
#include "imacatch/planning/velocity_matching_planner.hpp"
#include "imacatch/qp/axis_planner_qp.hpp"
#include "planning_checks.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

namespace imacatch::planning {
namespace {

ReferenceState start_state(double t = 0.0) {
  ReferenceState s;
  s.t = t;
  s.x << 0.45, 0.0, 0.47, 0.0, 0.0, 0.0;
  return s;
}

CatchTarget drop_target(double t_c = 0.2428) {
  // Reference drop: ball centre from 0.67 m at rest, catch at 0.35 m + 0.031 m radius.
  const double vz = -9.81 * t_c;
  return CatchTarget{t_c, Eigen::Vector3d(0.45, 0.0, 0.35), Eigen::Vector3d(0.0, 0.0, vz)};
}

TEST(VelocityMatchingPlanner, ReferenceDropHitsTheKinematicBound) {
  VelocityMatchingPlanner vm;
  const ReferenceState s = start_state();
  const CatchTarget c = drop_target();
  ASSERT_EQ(vm.plan(s, c), PlanStatus::catch_plan);
  const Plan& p = vm.current_plan();
  EXPECT_EQ(p.T, 25);  // ceil(0.2428 / 0.01)
  EXPECT_NEAR(p.t_end(), c.t_c, 1e-12);
  test::expect_plan_within_limits(p, vm.config().limits);
  const Vec6 xe = p.euler_end();
  EXPECT_NEAR(xe(2), 0.35, 1e-9);
  EXPECT_NEAR(xe(0), 0.45, 1e-9);
  EXPECT_NEAR(xe(1), 0.0, 1e-9);
  const double bound = best_terminal_velocity(p.T, p.dt, 0.0, 0.35 - 0.47, 1.0, 6.0, c.velocity.z());
  EXPECT_NEAR(bound, -1.0, 1e-12);  // v_max binds
  EXPECT_NEAR(p.v(2, p.T - 1), bound, 1e-7);
  std::printf("[ figures  ] 1-D drop, first plan: T_p = %d, planned terminal v_z = %.6f m/s, ball %.4f m/s, "
              "kinematic bound %.6f m/s\n", p.T, p.v(2, p.T - 1), c.velocity.z(), bound);
  for (int a = 3; a < 6; ++a) EXPECT_NEAR(p.v(a, p.T - 1), 0.0, 1e-9);
}

TEST(VelocityMatchingPlanner, RandomProblemsRespectEveryConstraintAndReachTheTarget) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  VelocityMatchingPlanner vm;
  int solved = 0;
  for (int k = 0; k < 300; ++k) {
    ReferenceState s = start_state(0.1);
    s.x.head<3>() += 0.05 * Eigen::Vector3d(U(rng), U(rng), U(rng));
    s.v.head<3>() = 0.5 * Eigen::Vector3d(U(rng), U(rng), U(rng));
    s.x.tail<3>() = 0.2 * Eigen::Vector3d(U(rng), U(rng), U(rng));
    s.v.tail<3>() = 1.0 * Eigen::Vector3d(U(rng), U(rng), U(rng));
    CatchTarget c;
    c.t_c = s.t + 0.15 + 0.25 * (U(rng) + 1.0);
    c.position = Eigen::Vector3d(0.45, 0.0, 0.35) + 0.1 * Eigen::Vector3d(U(rng), U(rng), U(rng));
    c.velocity = Eigen::Vector3d(U(rng), 2.0 * U(rng), -2.0 + 1.5 * U(rng));
    const PlanStatus st = vm.plan(s, c);
    ASSERT_TRUE(st == PlanStatus::catch_plan || st == PlanStatus::nearest_feasible) << k;
    const Plan& p = vm.current_plan();
    test::expect_plan_within_limits(p, vm.config().limits);
    if (st == PlanStatus::catch_plan) {
      ++solved;
      const Vec6 xe = p.euler_end();
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(xe(a), c.position(a), 1e-9) << k;
      for (int a = 3; a < 6; ++a) EXPECT_NEAR(xe(a), 0.0, 1e-9) << k;
    }
  }
  EXPECT_GT(solved, 250);
}

TEST(VelocityMatchingPlanner, ExactMatchWhenTheLimitsAllow) {
  VelocityMatchingPlanner vm;
  for (double vt : {-0.3, -0.6, -0.9}) {
    CatchTarget c{0.3, Eigen::Vector3d(0.5, -0.05, 0.35), Eigen::Vector3d(0.2, -0.1, vt)};
    ASSERT_EQ(vm.plan(start_state(), c), PlanStatus::catch_plan);
    const Plan& p = vm.current_plan();
    for (int a = 0; a < 3; ++a) {
      // rho's pull on the terminal velocity is O(rho a_max dt) ~ 1e-6 m/s.
      EXPECT_NEAR(p.v(a, p.T - 1), c.velocity(a), 1e-5) << "axis " << a << " vt " << vt;
    }
  }
}

TEST(VelocityMatchingPlanner, TerminalErrorEqualsTheClosedFormBoundWhenNoMatchIsPossible) {
  // One axis (z) without a position box: random start velocity, distance, time, limits.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int binding = 0;
  for (int k = 0; k < 300; ++k) {
    PlannerConfig cfg;
    cfg.T_max = 60;
    cfg.limits = test::unbounded_box();
    cfg.limits.v_max(2) = 0.5 + 1.5 * U(rng);
    cfg.limits.a_max(2) = 2.0 + 8.0 * U(rng);
    VelocityMatchingPlanner vm(cfg);
    ReferenceState s = start_state();
    s.v(2) = cfg.limits.v_max(2) * (2.0 * U(rng) - 1.0);
    CatchTarget c = drop_target(0.02 + 0.55 * U(rng));
    c.position.z() = s.x(2) + (-0.25 + 0.3 * U(rng));
    c.velocity.z() = -4.0 + 5.0 * U(rng);
    const PlanStatus st = vm.plan(s, c);
    const Plan& p = vm.current_plan();
    const TerminalVelocityRange r =
        reachable_terminal_velocity(p.T, p.dt, s.v(2), c.position.z() - s.x(2), cfg.limits.v_max(2),
                                    cfg.limits.a_max(2));
    if (!r.feasible) {
      EXPECT_NE(st, PlanStatus::catch_plan) << k;
      continue;
    }
    ASSERT_EQ(st, PlanStatus::catch_plan) << k;
    const double best = std::clamp(c.velocity.z(), r.lo, r.hi);
    const double err_qp = std::abs(p.v(2, p.T - 1) - c.velocity.z());
    const double err_bound = std::abs(best - c.velocity.z());
    if (err_bound > 1e-3) {
      ++binding;
      EXPECT_NEAR(err_qp, err_bound, 1e-7) << "k " << k << " T " << p.T << " [" << r.lo << ", " << r.hi << "]";
    } else {
      EXPECT_NEAR(err_qp, err_bound, 1e-5) << k;  // rho's O(rho a dt) pull
    }
    EXPECT_NEAR(p.euler_end()(2), c.position.z(), 1e-9) << k;
  }
  EXPECT_GT(binding, 60);
}

TEST(KinematicBound, ContinuousLimitFromRest) {
  // dt -> 0 from rest. With exactly the time t = sqrt(2 |d| / a) the best is full acceleration,
  // -a t = -sqrt(2 a |d|); with more time the axis may first back up (no box) and reach -v_max.
  const double dt = 1e-5;
  const double t = std::sqrt(2.0 * 0.02 / 6.0);
  const int T = static_cast<int>(std::round(t / dt));
  EXPECT_NEAR(best_terminal_velocity(T, t / T, 0.0, -0.02, 1.0, 6.0, -3.0), -std::sqrt(2 * 6.0 * 0.02), 1e-3);
  EXPECT_NEAR(best_terminal_velocity(5000, 1e-4, 0.0, -0.02, 1.0, 6.0, -3.0), -1.0, 1e-9);
  EXPECT_NEAR(best_terminal_velocity(5000, 1e-4, 0.0, -0.12, 1.0, 6.0, -3.0), -1.0, 1e-9);
  EXPECT_FALSE(reachable_terminal_velocity(10, 0.01, 0.0, -0.5, 1.0, 6.0).feasible);
}

TEST(KinematicBound, ReachableDisplacementEqualsTheSampleSum) {
  // The closed-form ramp sums against the definition, sum_i dt min(v_max, v0 + (i+1) a_max dt)
  // (and the mirrored lower bound), also with an infinite limit and v0 outside the box.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double inf = std::numeric_limits<double>::infinity();
  for (int trial = 0; trial < 500; ++trial) {
    const int T = 1 + static_cast<int>(120 * U(rng));
    const double dt = 0.002 + 0.01 * U(rng);
    const double v_max = trial % 50 == 0 ? inf : 0.2 + 2.0 * U(rng);
    const double a_max = trial % 50 == 1 ? inf : 0.5 + 30.0 * U(rng);
    const double v0 = (trial % 7 == 0 ? 3.0 : 1.0) * (2.0 * U(rng) - 1.0);
    double lo_ref = 0.0, hi_ref = 0.0;
    for (int i = 0; i < T; ++i) {
      hi_ref += dt * std::min(v_max, v0 + (i + 1) * a_max * dt);
      lo_ref += dt * std::max(-v_max, v0 - (i + 1) * a_max * dt);
    }
    double lo = 0.0, hi = 0.0;
    reachable_displacement(T, dt, v0, v_max, a_max, lo, hi);
    if (std::isinf(hi_ref)) {
      EXPECT_EQ(hi, hi_ref) << "trial " << trial;
    } else {
      EXPECT_NEAR(hi, hi_ref, 1e-12 * std::max(1.0, std::abs(hi_ref))) << "trial " << trial;
    }
    if (std::isinf(lo_ref)) {
      EXPECT_EQ(lo, lo_ref) << "trial " << trial;
    } else {
      EXPECT_NEAR(lo, lo_ref, 1e-12 * std::max(1.0, std::abs(lo_ref))) << "trial " << trial;
    }
  }
}

TEST(KinematicBound, LowestRisingPositionEqualsTheSampleMinimum) {
  // Against the definition: the minimum over the positions after samples 0..T-2 of the sequence
  // v_i = min(v_max, v0 + (i+1) a_max dt).
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    const int T = 1 + static_cast<int>(120 * U(rng));
    const double dt = 0.002 + 0.01 * U(rng), a_max = 0.5 + 30.0 * U(rng), v_max = 0.3 + 2.0 * U(rng);
    const double x0 = U(rng), v0 = trial % 11 == 0 ? 0.0 : 2.0 * (2.0 * U(rng) - 1.0);
    double x = x0, lowest = T < 2 ? x0 : std::numeric_limits<double>::infinity();
    for (int i = 0; i + 1 < T; ++i) {
      x += dt * std::min(v_max, v0 + (i + 1) * a_max * dt);
      lowest = std::min(lowest, x);
    }
    EXPECT_NEAR(lowest_rising_position(T, dt, x0, v0, v_max, a_max), lowest, 1e-12) << "trial " << trial;
  }
}

TEST(KinematicBound, ABoxThatNoSequenceCanKeepIsInfeasibleForTheDenseSolver) {
  // Soundness against the independent verdict: random states near the lower box side (inside,
  // on it, just outside, moving either way). Whenever lowest_rising_position says no sequence
  // stays above x_min, the dense QP reports infeasible; the states it lets through include both
  // feasible and infeasible ones (the test is one-sided, and must keep feasible ones: a state
  // just below the box that returns after one sample).
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int refused = 0, kept_feasible = 0, kept_outside = 0;
  for (int trial = 0; trial < 300; ++trial) {
    qp::AxisPlannerProblem p;
    p.T = 2 + static_cast<int>(40 * U(rng));
    p.dt = 0.01;
    p.v_max = 1.0;
    p.a_max = 6.0;
    p.x_min = 0.25;
    p.x_max = 0.75;
    p.x0 = 0.25 + 0.004 * (2.0 * U(rng) - 1.0);
    p.v_prev = 0.3 * (2.0 * U(rng) - 1.0);
    p.x_target = 0.26 + 0.1 * U(rng);
    p.v_target = 2.0 * U(rng);
    qp::AxisPlannerQp dense(64);
    dense.set_structured(false);
    const qp::Status verdict = dense.solve(p);
    if (lowest_rising_position(p.T, p.dt, p.x0, p.v_prev, p.v_max, p.a_max) < p.x_min) {
      ++refused;
      EXPECT_EQ(verdict, qp::Status::infeasible) << "trial " << trial;
    } else if (verdict == qp::Status::optimal) {
      ++kept_feasible;
      if (p.x0 < p.x_min) ++kept_outside;
    }
  }
  EXPECT_GT(refused, 30);
  EXPECT_GT(kept_feasible, 30);
  EXPECT_GT(kept_outside, 5);
}

TEST(VelocityMatchingPlanner, AStateJustOutsideTheBoxThatCanReturnIsStillPlanned) {
  // At rest 0.3 mm below x_min: x_0 itself is not a constrained position, and the first sample can
  // already return inside (0.01 s at up to 0.06 m/s), so the problem is feasible (the dense QP,
  // the independent verdict, solves it) and must not be declared infeasible.
  VelocityMatchingPlanner vm;
  ReferenceState s = start_state();
  s.x(0) = 0.2497;
  const CatchTarget c{0.3, Eigen::Vector3d(0.30, 0.0, 0.47), Eigen::Vector3d(0.2, 0.0, 0.0)};
  EXPECT_GE(lowest_rising_position(30, 0.01, s.x(0), 0.0, 1.0, 6.0), 0.25);
  EXPECT_EQ(vm.plan(s, c), PlanStatus::catch_plan);
  EXPECT_FALSE(vm.outcome(0).braking);
  qp::AxisPlannerQp dense(vm.config().T_max);
  dense.set_structured(false);
  EXPECT_EQ(dense.solve(vm.problem(0)), qp::Status::optimal);
}

TEST(VelocityMatchingPlanner, AStopBeyondThePositionBoxIsInfeasibleWithoutASolve) {
  // At x = 0.2509 (box from 0.25) moving at -0.15 m/s: braking at 6 m/s^2 stops 1.9 mm further,
  // outside the box, so every sequence leaves it. The planner brakes at once; the dense QP (the
  // independent verdict) agrees that the axis problem is infeasible.
  VelocityMatchingPlanner vm;
  ReferenceState s = start_state();
  s.x(0) = 0.2509;
  s.v(0) = -0.15;
  const CatchTarget c{0.15, Eigen::Vector3d(0.2976, 0.0, 0.47), Eigen::Vector3d(1.87, 0.0, 0.0)};
  ASSERT_LT(lowest_rising_position(15, 0.01, s.x(0), s.v(0), 1.0, 6.0), 0.25);
  EXPECT_EQ(vm.plan(s, c), PlanStatus::infeasible);
  EXPECT_TRUE(vm.outcome(0).braking);
  EXPECT_FALSE(vm.outcome(0).clamped);  // no nearest-feasible re-solve either
  qp::AxisPlannerQp dense(vm.config().T_max);
  dense.set_structured(false);
  EXPECT_EQ(dense.solve(vm.problem(0)), qp::Status::infeasible);
  // The braking plan decelerates at a_max to rest (and so leaves the box by the 1.9 mm).
  const Plan& plan = vm.current_plan();
  const double dv = vm.config().limits.a_max(0) * plan.dt;
  for (int i = 0; i < plan.T; ++i) {
    EXPECT_NEAR(plan.v(0, i), -std::max(0.15 - (i + 1) * dv, 0.0), 1e-12) << "sample " << i;
  }
}

TEST(VelocityMatchingPlanner, AFirstPlanRestingOnThePositionBoxStartsFromTheClimb) {
  // A first plan from x = 0.45 to 4.9 mm above the box's x_min = 0.25 m, arriving at +0.53 m/s:
  // the basket must rest on the box and climb at a_max (the fastest climb bounds the terminal
  // velocity at 0.21 m/s). From a cold start Goldfarb-Idnani walked the touch point along the box
  // (24 working-set changes); from the climb guess it settles at once. Same optimum as dense.
  VelocityMatchingPlanner vm;
  const CatchTarget c{0.775, Eigen::Vector3d(0.254851, 0.0, 0.47), Eigen::Vector3d(0.5283, 0.0, 0.0)};
  ASSERT_EQ(vm.plan(start_state(), c), PlanStatus::catch_plan);
  const qp::AxisPlannerQp& q = vm.axis_qp(0);
  ASSERT_EQ(q.last_path(), qp::AxisPlannerPath::structured);
  EXPECT_LE(q.info().iterations, 3);
  qp::AxisPlannerQp dense(vm.config().T_max);
  dense.set_structured(false);
  ASSERT_EQ(dense.solve(vm.problem(0)), qp::Status::optimal);
  const Eigen::VectorXd v = vm.current_plan().v.row(0).head(vm.problem(0).T).transpose();
  EXPECT_LT((v - Eigen::VectorXd(dense.v())).lpNorm<Eigen::Infinity>(), 1e-8);
  EXPECT_NEAR(v(vm.problem(0).T - 1), 0.2115, 2e-3);  // the climb's terminal velocity
}

TEST(VelocityMatchingPlanner, AFirstPlanThatReversesStartsFromTheRelaxedClosedForm) {
  // A throw of configs/throw-3d.yaml (seed 8) seen first at 0.663 s to go, with the basket at
  // y = -0.3 m: the catch is 0.23 m further back in y, arriving at +1.03 m/s (v_max 1 m/s). The
  // y axis must run back at up to v_max and return; the clipped closed form settles but cuts the
  // velocity box there, and its line clipped to the box starts the structured solver 2 working-set
  // solves from the optimum (the non-unique envelope: 9). Same optimum as the dense solver.
  VelocityMatchingPlanner vm;
  ReferenceState s = start_state();
  s.x(0) = 0.5;
  s.x(1) = -0.3;
  const CatchTarget c{0.6633, Eigen::Vector3d(0.3666, -0.5307, 0.35), Eigen::Vector3d(-0.9, 1.027, -3.18)};
  ASSERT_EQ(vm.plan(s, c), PlanStatus::catch_plan);
  const qp::AxisPlannerProblem& p = vm.problem(1);
  ASSERT_EQ(p.T, 67);
  const qp::AxisPlannerQp& q = vm.axis_qp(1);
  ASSERT_EQ(q.last_path(), qp::AxisPlannerPath::structured);
  EXPECT_LE(q.info().iterations, 2);
  qp::AxisPlannerQp dense(vm.config().T_max);
  dense.set_structured(false);
  ASSERT_EQ(dense.solve(p), qp::Status::optimal);
  const Eigen::VectorXd v = vm.current_plan().v.row(1).head(p.T).transpose();
  EXPECT_LT((v - Eigen::VectorXd(dense.v())).lpNorm<Eigen::Infinity>(), 1e-8);
  EXPECT_NEAR(v.minCoeff(), -1.0, 1e-9);  // the velocity box holds the run back
  EXPECT_NEAR(v(p.T - 1), 1.0, 1e-9);     // and the arrival
}

TEST(VelocityMatchingPlanner, AFirstPlanOnAVelocityPlateauStartsFromThePlateauGuess) {
  // The same throw at configs/throw-3d.yaml's speed caps (box corners at 0.6 of 1.7 m/s and
  // 2.5 rad/s: 0.589 m/s per linear axis, 1.06 rad/s on the two tilt axes), the basket turning
  // to face the ball. y runs back on a plateau at -v_max for 22 samples, the pitch axis turns
  // 0.65 rad on one at +v_max for 52: the relaxed closed-form line cuts the box on one side, and
  // the plateau guess (one common ramp rate onto and off the plateau) gives each optimum's
  // working set: one working-set solve (from the relaxed line clipped to the box: 20 and 3).
  // Same optima as the dense solver.
  PlannerConfig cfg;
  cap_corner_speed(cfg.limits, 0, 3, 0.6 * 1.7);
  cap_corner_speed(cfg.limits, 3, 2, 0.6 * 2.5);
  VelocityMatchingPlanner vm(cfg);
  ReferenceState s = start_state();
  s.x(0) = 0.5;
  s.x(1) = -0.3;
  CatchTarget c{0.6633, Eigen::Vector3d(0.3666, -0.5307, 0.35), Eigen::Vector3d(-0.9, 1.027, -3.18)};
  c.orientation = Eigen::Vector3d(0.2684, 0.6482, 0.0);
  ASSERT_EQ(vm.plan(s, c), PlanStatus::catch_plan);
  for (const int a : {1, 4}) {
    const qp::AxisPlannerProblem& p = vm.problem(a);
    const qp::AxisPlannerQp& q = vm.axis_qp(a);
    ASSERT_EQ(q.last_path(), qp::AxisPlannerPath::structured) << "axis " << a;
    EXPECT_EQ(q.info().iterations, 1) << "axis " << a;
    qp::AxisPlannerQp dense(vm.config().T_max);
    dense.set_structured(false);
    ASSERT_EQ(dense.solve(p), qp::Status::optimal) << "axis " << a;
    const Eigen::VectorXd v = vm.current_plan().v.row(a).head(p.T).transpose();
    EXPECT_LT((v - Eigen::VectorXd(dense.v())).lpNorm<Eigen::Infinity>(), 1e-8) << "axis " << a;
    int plateau = 0;
    for (int i = 0; i + 1 < p.T; ++i) plateau += std::abs(std::abs(v(i)) - p.v_max) < 1e-9 ? 1 : 0;
    EXPECT_GE(plateau, a == 1 ? 20 : 50) << "axis " << a;
  }
}

TEST(VelocityMatchingPlanner, UnreachableCatchPlansToTheNearestFeasiblePoint) {
  VelocityMatchingPlanner vm;
  // 0.4 m down in 0.1 s: at most ~0.07 m reachable.
  CatchTarget c{0.1, Eigen::Vector3d(0.45, 0.0, 0.07), Eigen::Vector3d(0, 0, -1.0)};
  EXPECT_EQ(vm.plan(start_state(), c), PlanStatus::nearest_feasible);
  EXPECT_TRUE(vm.outcome(2).clamped);
  test::expect_plan_within_limits(vm.current_plan(), vm.config().limits);
  // Below the box (z_min = 0.22): clamped into it.
  CatchTarget below{0.5, Eigen::Vector3d(0.45, 0.0, 0.1), Eigen::Vector3d(0, 0, -1.0)};
  EXPECT_EQ(vm.plan(start_state(), below), PlanStatus::nearest_feasible);
  EXPECT_GE(vm.current_plan().euler_end()(2), 0.22 - 1e-9);
  // No usable target: hold (brake).
  ReferenceState moving = start_state();
  moving.v(2) = -0.8;
  CatchTarget bad = c;
  bad.t_c = NAN;
  EXPECT_EQ(vm.plan(moving, bad), PlanStatus::hold);
  const Plan& h = vm.current_plan();
  test::expect_plan_within_limits(h, test::unbounded_box());
  EXPECT_NEAR(h.v(2, h.T - 1), 0.0, 1e-12);
}

TEST(VelocityMatchingPlanner, ATargetOutsideThePositionBoxIsClampedIntoIt) {
  // x = 0.80 m is beyond the box's 0.75 m though within reach: the axis goes straight to its
  // nearest feasible target (no failed QP first), and that plan is the planner's own optimum for
  // the point it ends at (a fresh planner aimed there returns the same velocities).
  VelocityMatchingPlanner vm;
  const CatchTarget c{0.5, Eigen::Vector3d(0.80, 0.0, 0.35), Eigen::Vector3d(0.3, 0, -1.0)};
  ASSERT_EQ(vm.plan(start_state(), c), PlanStatus::nearest_feasible);
  EXPECT_TRUE(vm.outcome(0).clamped);
  EXPECT_FALSE(vm.outcome(2).clamped);
  const Plan& p = vm.current_plan();
  test::expect_plan_within_limits(p, vm.config().limits);
  const double x_end = p.euler_end()(0);
  EXPECT_LE(x_end, 0.75);
  EXPECT_GT(x_end, 0.75 - 1e-3);
  VelocityMatchingPlanner fresh;
  CatchTarget at_end = c;
  at_end.position.x() = x_end;
  ASSERT_EQ(fresh.plan(start_state(), at_end), PlanStatus::catch_plan);
  for (int i = 0; i < p.T; ++i) EXPECT_NEAR(fresh.current_plan().v(0, i), p.v(0, i), 1e-8) << i;
}

TEST(VelocityMatchingPlanner, FreezesInTheFinalApproach) {
  VelocityMatchingPlanner vm;
  const CatchTarget c = drop_target();
  ASSERT_EQ(vm.plan(start_state(), c), PlanStatus::catch_plan);
  EXPECT_EQ(vm.plan(start_state(c.t_c - 0.005), c), PlanStatus::frozen);
}

TEST(VelocityMatchingPlanner, ConfigValidationNamesTheField) {
  PlannerConfig c;
  c.limits.a_max(4) = 0.0;
  try {
    VelocityMatchingPlanner vm(c);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("PlannerConfig.limits.a_max[4]"), std::string::npos) << e.what();
  }
  PlannerConfig d;
  d.dt_p = 0.0;
  EXPECT_THROW(FixedPositionPlanner{d}, std::invalid_argument);
}

TEST(FixedPositionPlanner, GoesToTheCatchPointAndWaitsAtRest) {
  FixedPositionPlanner fp;
  const CatchTarget c{0.6, Eigen::Vector3d(0.40, -0.3, 0.35), Eigen::Vector3d(0, 1.0, -3.0)};
  ASSERT_EQ(fp.plan(start_state(), c), PlanStatus::catch_plan);
  const Plan& p = fp.current_plan();
  test::expect_plan_within_limits(p, PlannerConfig{}.limits);
  EXPECT_GE(p.t_end(), c.t_c - 1e-12);
  EXPECT_LT(fp.arrival_time(), c.t_c);
  for (int a = 0; a < 6; ++a) EXPECT_NEAR(p.v(a, p.T - 1), 0.0, 1e-12);
  // The sampled profile's positions reach the target to O(a dt^2).
  const Vec6 xe = p.euler_end();
  EXPECT_NEAR(xe(0), 0.40, 2e-3);
  EXPECT_NEAR(xe(1), -0.3, 2e-3);
  EXPECT_NEAR(xe(2), 0.35, 2e-3);
  // Reference drop: rest-to-rest 0.12 m needs 2 sqrt(0.12 / 6) = 0.283 s > t_c: late.
  EXPECT_EQ(fp.plan(start_state(), drop_target()), PlanStatus::late);
  EXPECT_NEAR(fp.arrival_time(), 2.0 * std::sqrt(0.12 / 6.0), 1e-9);
}

TEST(FixedPositionPlanner, ProfileIsTimeOptimalAndWithinLimits) {
  for (double v0 : {-0.9, -0.3, 0.0, 0.4, 0.95}) {
    for (double d : {-0.4, -0.05, 0.0, 0.02, 0.3}) {
      const RestToRestProfile p = RestToRestProfile::make(0.0, v0, d, 1.0, 6.0);
      double x = 0.0, v = p.velocity(0.0);
      EXPECT_NEAR(v, v0, 1e-12);
      const double h = 1e-5;
      for (double s = 0.0; s < p.duration() + 0.01; s += h) {
        const double vn = p.velocity(s + h);
        EXPECT_LE(std::abs(vn), 1.0 + 1e-12);
        EXPECT_LE(std::abs(vn - v), 6.0 * h + 1e-9);
        x += 0.5 * h * (v + vn);
        v = vn;
      }
      EXPECT_NEAR(x, d, 1e-4) << v0 << " " << d;
      EXPECT_EQ(v, 0.0);
    }
  }
}

}  // namespace
}  // namespace imacatch::planning

namespace imacatch::planning {
namespace {

TEST(CatchHeightSelector, OldFormulationPicksAMeetingHeightAboveTheFixedOne) {
  // Reference drop seen 20 ms after release; robot at rest at 0.47 m.
  const PlannerConfig pc;
  CatchHeightSelector sel(CatchHeightConfig{}, pc);
  ReferenceState now;
  now.t = 0.02;
  now.x << 0.45, 0.0, 0.47, 0.0, 0.0, 0.0;
  const double z0 = 0.67 - 0.031 - 0.5 * 9.81 * 0.02 * 0.02, vz0 = -9.81 * 0.02;
  const CatchHeightResult r = sel.select(now, 0.02, z0, vz0, 9.81, 0.35);
  ASSERT_EQ(r.status, qp::Status::optimal);
  EXPECT_TRUE(r.met);
  EXPECT_GE(r.height, 0.35);
  EXPECT_LE(r.height, 0.75);
  // The ball's catching point is at that height at the meeting time (within one sample).
  const double s = r.t_meet - 0.02;
  EXPECT_NEAR(z0 + vz0 * s - 0.5 * 9.81 * s * s, r.height, 9.81 * 0.3 * 0.01 + 1e-3);
  // No meeting (ball far below the workspace floor): fallback height.
  const CatchHeightResult none = sel.select(now, 0.02, 0.1, -1.0, 9.81, 0.35);
  EXPECT_FALSE(none.met);
  EXPECT_EQ(none.height, 0.35);
  CatchHeightConfig bad;
  bad.gamma = bad.beta;
  EXPECT_THROW(CatchHeightSelector(bad, pc), std::invalid_argument);
}

}  // namespace
}  // namespace imacatch::planning
