// The closed-form planner-axis path (axis_closed_form.hpp) against a cold dense solve: it must
// return the dense optimum whenever it answers, answer whenever the dense optimum has no active
// row but acceleration rows and (possibly) the terminal velocity, and refuse otherwise.
#include "imacatch/qp/axis_closed_form.hpp"
#include "imacatch/qp/axis_planner_qp.hpp"
#include "axis_test_utils.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace imacatch::qp {
namespace {

using test::random_planner_problem;

Eigen::VectorXd dense_optimum(const AxisPlannerProblem& p, double& cost) {
  AxisPlannerQp dense(p.T);
  dense.set_structured(false);
  EXPECT_EQ(dense.solve(p), Status::optimal);
  cost = dense.cost();
  return dense.v();
}

// Rows of the dense optimum within tol of their bounds, the terminal velocity row excluded.
int near_active_rows(const AxisPlannerProblem& p, const Eigen::VectorXd& v, double tol) {
  int n = 0;
  double prev = p.v_prev, x = p.x0;
  for (int i = 0; i < p.T; ++i) {
    const bool last = i + 1 == p.T;
    if (!last && std::abs(std::abs(v[i]) - p.v_max) < tol) ++n;
    if (std::abs(std::abs(v[i] - prev) - p.dt * p.a_max) < tol) ++n;
    x += p.dt * v[i];
    if (!last && (std::abs(x - p.x_min) < tol || std::abs(x - p.x_max) < tol)) ++n;
    prev = v[i];
  }
  return n;
}

// Position rows and velocity rows other than the terminal one within tol of their bounds at v:
// the rows the closed form cannot hold.
int near_active_box_or_speed_rows(const AxisPlannerProblem& p, const Eigen::VectorXd& v, double tol) {
  int n = 0;
  double x = p.x0;
  for (int i = 0; i + 1 < p.T; ++i) {
    if (std::abs(std::abs(v[i]) - p.v_max) < tol) ++n;
    x += p.dt * v[i];
    if (std::abs(x - p.x_min) < tol || std::abs(x - p.x_max) < tol) ++n;
  }
  return n;
}

// Acceleration rows of v at their bounds (within tol), by natural index: side +1 lower, -1 upper.
std::vector<int> acceleration_sides(const AxisPlannerProblem& p, const Eigen::VectorXd& v, double tol) {
  std::vector<int> side(static_cast<std::size_t>(p.T), 0);
  double prev = p.v_prev;
  const double dv = p.dt * p.a_max;
  for (int i = 0; i < p.T; ++i) {
    const double a = v[i] - prev;
    side[static_cast<std::size_t>(i)] = std::abs(a + dv) < tol ? 1 : std::abs(a - dv) < tol ? -1 : 0;
    prev = v[i];
  }
  return side;
}

// A planner axis at the planner's limits (1 m/s, 6 m/s^2), no box, from rest at 0.
AxisPlannerProblem at_planner_limits(int T, double rho, double x_target) {
  AxisPlannerProblem p;
  p.T = T;
  p.rho = rho;
  p.v_max = 1.0;
  p.a_max = 6.0;
  p.x_target = x_target;
  return p;
}

// Wide limits: the optimum has no active row (the velocity match is within reach).
AxisPlannerProblem free_problem(std::mt19937& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  AxisPlannerProblem p;
  p.T = std::uniform_int_distribution<int>(2, 100)(rng);
  p.dt = 0.01;
  p.rho = std::pow(10.0, -5.0 + 3.0 * std::abs(U(rng)));
  p.v_max = 1.0;
  p.a_max = 25.0;
  p.x0 = 0.4 + 0.1 * U(rng);
  p.v_prev = 0.2 * U(rng);
  const double tau = p.T * p.dt;
  p.x_target = p.x0 + 0.2 * tau * U(rng);
  p.v_target = 0.3 * U(rng);
  p.x_min = -1.0;
  p.x_max = 2.0;
  return p;
}

TEST(qpAxisClosedForm, NoActiveRowEqualsTheDenseOptimum) {
  std::mt19937 rng(7);
  Eigen::VectorXd v(100);
  int answered = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const AxisPlannerProblem p = free_problem(rng);
    double cost = 0.0;
    const Eigen::VectorXd ref = dense_optimum(p, cost);
    if (near_active_rows(p, ref, 1e-9) > 0 || std::abs(ref[p.T - 1]) >= p.v_max - 1e-9) continue;
    AxisClosedForm cf;
    ASSERT_TRUE(solve_axis_closed_form(p, v, cf)) << "trial " << trial << " T " << p.T;
    ++answered;
    EXPECT_EQ(cf.terminal_side, 0);
    EXPECT_LT((v.head(p.T) - ref).lpNorm<Eigen::Infinity>(), 1e-9) << "trial " << trial;
    EXPECT_NEAR(cf.cost, cost, 1e-10 * std::max(1.0, cost)) << "trial " << trial;
  }
  EXPECT_GT(answered, 150);
}

TEST(qpAxisClosedForm, TerminalVelocityPinnedEqualsTheDenseOptimum) {
  // A ball faster than the planner's v_max: v_o = +-(1.2..3) m/s with |v| <= 1 m/s.
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Eigen::VectorXd v(100);
  int pinned_low = 0, pinned_up = 0;
  for (int trial = 0; trial < 200; ++trial) {
    AxisPlannerProblem p = free_problem(rng);
    p.T = std::max(p.T, 30);  // time to reach v_max within a_max
    const double sign = U(rng) < 0.5 ? -1.0 : 1.0;
    p.v_target = sign * (1.2 + 1.8 * U(rng));
    p.x_target = p.x0 + sign * 0.5 * p.T * p.dt * U(rng) * 0.5;
    double cost = 0.0;
    const Eigen::VectorXd ref = dense_optimum(p, cost);
    AxisClosedForm cf;
    const bool ok = solve_axis_closed_form(p, v, cf);
    if (near_active_rows(p, ref, 1e-9) > 0) {
      EXPECT_FALSE(ok && (v.head(p.T) - ref).lpNorm<Eigen::Infinity>() > 1e-8) << "trial " << trial;
      continue;
    }
    ASSERT_TRUE(ok) << "trial " << trial;
    EXPECT_EQ(cf.terminal_side, sign < 0 ? 1 : -1);
    EXPECT_DOUBLE_EQ(v[p.T - 1], sign * p.v_max);
    EXPECT_LT((v.head(p.T) - ref).lpNorm<Eigen::Infinity>(), 1e-9) << "trial " << trial;
    EXPECT_NEAR(cf.cost, cost, 1e-10 * std::max(1.0, cost)) << "trial " << trial;
    (sign < 0 ? pinned_low : pinned_up)++;
  }
  EXPECT_GT(pinned_low, 40);
  EXPECT_GT(pinned_up, 40);
}

TEST(qpAxisClosedForm, ConstrainedProblemsAreRefusedOrExact) {
  // The randomised problems of the structured solver's tests: velocity, acceleration and
  // position rows often active. An answer must be the dense optimum; a refusal must have a row
  // (other than the terminal velocity) active at the dense optimum.
  std::mt19937 rng(9);
  Eigen::VectorXd v(100);
  int answered = 0, refused = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int T = std::uniform_int_distribution<int>(2, 100)(rng);
    const AxisPlannerProblem p = random_planner_problem(rng, T, /*wide=*/trial % 2 == 1);
    double cost = 0.0;
    const Eigen::VectorXd ref = dense_optimum(p, cost);
    AxisClosedForm cf;
    if (solve_axis_closed_form(p, v, cf)) {
      ++answered;
      EXPECT_LT((v.head(T) - ref).lpNorm<Eigen::Infinity>(), 1e-8) << "trial " << trial;
      EXPECT_NEAR(cf.cost, cost, 1e-9 * std::max(1.0, cost)) << "trial " << trial;
    } else {
      ++refused;
      // Only a position or a non-terminal velocity row active at the optimum makes it refuse.
      EXPECT_GT(near_active_box_or_speed_rows(p, ref, 1e-7), 0) << "trial " << trial << " T " << T;
    }
  }
  EXPECT_GT(answered, 50);
  EXPECT_GT(refused, 50);
}

TEST(qpAxisClosedForm, AccelerationRampsEqualTheDenseOptimum) {
  // A ball beyond the planner's reach (v_o 1.5..5 m/s against v_max = 1 m/s, a_max = 6 m/s^2)
  // with a small displacement: the optimum runs a full-acceleration ramp into v_max at the end and
  // often one from v_prev at the start (the thrower's axes). Whenever the dense optimum holds no
  // position and no non-terminal velocity row, the closed form must answer, with the dense
  // optimum and its acceleration rows (the ramps) as the working set it reports (within its step
  // budget).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Eigen::VectorXd v(150);
  int answered = 0, eligible = 0, ramps_both = 0;
  for (int trial = 0; trial < 400; ++trial) {
    AxisPlannerProblem p = at_planner_limits(std::uniform_int_distribution<int>(10, 150)(rng),
                                             std::pow(10.0, -5.0 + 3.0 * U(rng)), 0.0);
    const double sign = U(rng) < 0.5 ? -1.0 : 1.0;
    p.dt = 0.009 + 0.001 * U(rng);
    p.x0 = 0.45;
    p.v_prev = 0.9 * (2.0 * U(rng) - 1.0);
    p.v_target = sign * (1.5 + 3.5 * U(rng));
    p.x_target = p.x0 + 0.3 * (2.0 * U(rng) - 1.0) * std::min(1.0, p.T * p.dt);
    p.x_min = -1.0;
    p.x_max = 2.0;
    AxisPlannerQp dense(p.T);
    dense.set_structured(false);
    if (dense.solve(p) != Status::optimal) continue;  // unreachable target
    const Eigen::VectorXd ref = dense.v();
    if (near_active_box_or_speed_rows(p, ref, 1e-9) > 0) continue;
    ++eligible;
    AxisClosedForm cf;
    if (!solve_axis_closed_form(p, v, cf)) continue;  // the step budget: left to the solvers
    ++answered;
    EXPECT_LT((v.head(p.T) - ref).lpNorm<Eigen::Infinity>(), 1e-9) << "trial " << trial;
    EXPECT_NEAR(cf.cost, dense.cost(), 1e-10 * std::max(1.0, dense.cost())) << "trial " << trial;
    EXPECT_LE(cf.pattern_steps, kMaxPatternSteps);
    // The reported ramps are exactly the acceleration rows at their bounds (away from ties).
    const std::vector<int> sides = acceleration_sides(p, v.head(p.T), 1e-12);
    for (int i = 0; i < p.T; ++i) {
      const int expected = i < cf.ramp_start ? cf.start_side : i >= p.T - cf.ramp_end ? cf.end_side : 0;
      EXPECT_EQ(sides[static_cast<std::size_t>(i)], expected) << "trial " << trial << " i " << i;
    }
    if (cf.ramp_start > 0 && cf.ramp_end > 0) ++ramps_both;
  }
  EXPECT_GT(eligible, 200);
  // kMaxPatternSteps leaves about 1 in 1000 of these to the active-set solvers (2 of 1845 on
  // another seed); without the halved steps or the bang-bang candidate 13-25 % were refused.
  EXPECT_GE(answered, eligible - 2);
  EXPECT_GT(ramps_both, 30);
}

TEST(qpAxisClosedForm, InvalidOrOutOfScopeInputIsRefused) {
  const AxisPlannerProblem p = at_planner_limits(10, 1e-3, 0.01);
  Eigen::VectorXd v(10);
  AxisClosedForm cf;
  ASSERT_TRUE(solve_axis_closed_form(p, v, cf));
  AxisPlannerProblem q = p;
  q.T = 1;  // no free variable: left to the solvers
  EXPECT_FALSE(solve_axis_closed_form(q, v, cf));
  q = p;
  q.T = 11;  // beyond the output's capacity
  EXPECT_FALSE(solve_axis_closed_form(q, v, cf));
  q = p;
  q.v_target = std::nan("");
  EXPECT_FALSE(solve_axis_closed_form(q, v, cf));
  q = p;
  q.x_max = 0.005;  // target outside the box
  EXPECT_FALSE(solve_axis_closed_form(q, v, cf));
  q = p;
  q.x_target = 1.0;  // unreachable: the clipped line cannot keep the velocity box
  EXPECT_FALSE(solve_axis_closed_form(q, v, cf));
}

TEST(qpAxisClosedForm, AxisPlannerQpTakesItAndWarmStartsTheStructuredSolver) {
  AxisPlannerProblem p = at_planner_limits(40, 1e-5, -0.2);
  p.v_target = -2.5;  // out of the velocity box: pinned at -v_max
  AxisPlannerQp q(50);
  ASSERT_EQ(q.solve(p), Status::optimal);
  EXPECT_EQ(q.last_path(), AxisPlannerPath::closed_form);
  EXPECT_EQ(q.structured_solver().working(AxisRow::velocity, 0), 1);  // lower side, j = 0
  double cost = 0.0;
  const Eigen::VectorXd ref = dense_optimum(p, cost);
  EXPECT_LT((Eigen::VectorXd(q.v()) - ref).lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_NEAR(q.cost(), cost, 1e-12 + 1e-10 * cost);
  // A failed attempt changes nothing.
  AxisPlannerProblem hard = p;
  hard.x_target = 0.3;  // 0.3 m up in 0.4 s from rest while ending at -1 m/s: v_max rows active
  const Eigen::VectorXd before = q.v();
  EXPECT_FALSE(q.try_closed_form(hard));
  EXPECT_EQ(Eigen::VectorXd(q.v()), before);
  ASSERT_EQ(q.solve(hard), Status::optimal);
  EXPECT_NE(q.last_path(), AxisPlannerPath::closed_form);
}

// A reversal (the thrower's flight 7, y axis, first plan): 0.23 m back from rest in 0.66 s,
// arriving at +1.03 m/s with v_max = 1 m/s. The clipped line settles (a ramp down, one up, the
// terminal row pinned at +v_max) but overshoots -v_max in mid-course. The refusal says so and
// leaves that line in v; it is the dense optimum of the same problem without the non-terminal
// velocity rows (the independent truth, DenseQp on the dense form with those bounds removed).
AxisPlannerProblem reversal_problem() {
  AxisPlannerProblem p = at_planner_limits(67, 1e-5, -0.5307);
  p.dt = 0.0099;
  p.x0 = -0.3;
  p.v_target = 1.027;
  p.x_min = -0.65;
  p.x_max = 0.65;
  return p;
}

TEST(qpAxisClosedForm, ARefusalThatCutsTheVelocityBoxLeavesTheRelaxedOptimum) {
  const AxisPlannerProblem p = reversal_problem();
  Eigen::VectorXd v(p.T);
  AxisClosedForm cf;
  ASSERT_FALSE(solve_axis_closed_form(p, v, cf, /*clip=*/true));
  ASSERT_TRUE(cf.relaxed);
  EXPECT_EQ(cf.terminal_side, -1);  // pinned at +v_max
  EXPECT_LT(v.minCoeff(), -p.v_max - 1e-3);  // it cuts the box
  DenseProblem d = axis_planner_dense_form(p);
  d.lb.head(p.T - 1).setConstant(-std::numeric_limits<double>::infinity());
  d.ub.head(p.T - 1).setConstant(std::numeric_limits<double>::infinity());
  const test::Problem t = test::to_test_problem(d);
  DenseQp dense(p.T, static_cast<int>(d.A.rows()));
  test::load(dense, t);
  ASSERT_EQ(dense.solve(), Status::optimal);
  EXPECT_LT((v - Eigen::VectorXd(dense.x())).lpNorm<Eigen::Infinity>(), 1e-8);
  // A line that does not settle is no relaxed pattern: clip = false refuses the ramps.
  AxisClosedForm unclipped;
  EXPECT_FALSE(solve_axis_closed_form(p, v, unclipped, /*clip=*/false));
  EXPECT_FALSE(unclipped.relaxed);
}

TEST(qpAxisClosedForm, TheRelaxedLineClippedToTheBoxWarmStartsTheStructuredSolver) {
  // From that line clipped to the velocity box the structured solver reaches the true optimum
  // (the dense solve of the full problem) in at most 2 working-set solves; from a cold start it
  // needs more. Without a relaxed refusal the guess is refused and changes nothing.
  const AxisPlannerProblem p = reversal_problem();
  double cost = 0.0;
  const Eigen::VectorXd ref = dense_optimum(p, cost);
  AxisPlannerQp q(100);
  ASSERT_FALSE(q.try_closed_form(p, /*clip=*/true));
  ASSERT_TRUE(q.guess_relaxed_working_set(p));
  ASSERT_EQ(q.solve(p, /*closed_form=*/false), Status::optimal);
  EXPECT_EQ(q.last_path(), AxisPlannerPath::structured);
  EXPECT_LT((Eigen::VectorXd(q.v()) - ref).lpNorm<Eigen::Infinity>(), 1e-8);
  const int guessed = q.info().iterations;
  EXPECT_LE(guessed, 2);  // 3 from the line not clipped to the box, 6 cold
  AxisPlannerQp cold(100);
  cold.reset_warm_start();
  ASSERT_EQ(cold.solve(p, /*closed_form=*/false), Status::optimal);
  EXPECT_LT((Eigen::VectorXd(cold.v()) - ref).lpNorm<Eigen::Infinity>(), 1e-8);
  EXPECT_GT(cold.info().iterations, guessed);
  AxisPlannerProblem easy = p;
  easy.x_target = -0.2;  // 0.1 m on, ending at +v_max: the clipped line holds
  ASSERT_TRUE(q.try_closed_form(easy, /*clip=*/true));
  EXPECT_FALSE(q.guess_relaxed_working_set(easy));
  EXPECT_FALSE(q.guess_relaxed_working_set(p));  // a refusal of another problem does not carry over
}

}  // namespace
}  // namespace imacatch::qp
