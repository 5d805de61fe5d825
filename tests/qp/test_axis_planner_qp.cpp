// AxisPlannerQp (eq:general_QP_formulation, one axis) against a cold DenseQp solve of its dense
// form, KKT conditions, warm-started receding-horizon sequences, infeasible velocity matches.
#include "imacatch/qp/axis_planner_qp.hpp"
#include "axis_test_utils.hpp"

#include <gtest/gtest.h>

#include <random>

namespace imacatch::qp {
namespace {

using test::random_planner_problem;
using test::to_test_problem;

TEST(qpAxisPlanner, EqualsDenseSolverOnRandomProblems) {
  std::mt19937 rng(21);
  AxisPlannerQp planner(100);
  for (int trial = 0; trial < 150; ++trial) {
    const int T = std::uniform_int_distribution<int>(1, 100)(rng);
    const AxisPlannerProblem p = random_planner_problem(rng, T);
    ASSERT_EQ(planner.solve(p), Status::optimal) << "trial " << trial;
    const DenseProblem d = axis_planner_dense_form(p);
    DenseQp dense(T, static_cast<int>(d.A.rows()));
    const test::Problem tp = to_test_problem(d);
    test::load(dense, tp);
    ASSERT_EQ(dense.solve(), Status::optimal);
    const Eigen::VectorXd v = planner.v();
    EXPECT_LT((v - Eigen::VectorXd(dense.x())).lpNorm<Eigen::Infinity>(), 1e-8) << "trial " << trial;
    const auto e = test::kkt_error(tp, dense.x(), dense.y_bounds(), dense.y_rows());
    EXPECT_LT(e.max(), 1e-8) << "trial " << trial;
    // The planner cost includes the constant: 1/2 (v_{T-1} - v_o)^2 + rho/2 |Dv|^2.
    double cost = 0.5 * (v(T - 1) - p.v_target) * (v(T - 1) - p.v_target);
    double prev = p.v_prev;
    for (int i = 0; i < T; ++i) {
      cost += 0.5 * p.rho * (v(i) - prev) * (v(i) - prev);
      prev = v(i);
    }
    EXPECT_NEAR(planner.cost(), cost, 1e-9 * std::max(1.0, cost));
    // Hard catch position.
    EXPECT_NEAR(p.x0 + p.dt * v.sum(), p.x_target, 1e-9);
  }
}

TEST(qpAxisPlanner, RecedingHorizonWarmStartsAgreeWithCold) {
  std::mt19937 rng(22);
  AxisPlannerQp warm(100);
  for (int run = 0; run < 10; ++run) {
    AxisPlannerProblem p = random_planner_problem(rng, 60);
    for (int tick = 0; tick < 20; ++tick) {
      AxisPlannerQp cold(100);
      ASSERT_EQ(cold.solve(p), Status::optimal);
      ASSERT_EQ(warm.solve(p), Status::optimal);
      EXPECT_LT((Eigen::VectorXd(warm.v()) - Eigen::VectorXd(cold.v())).lpNorm<Eigen::Infinity>(),
                1e-8);
      // Next tick: same T (re-planned target estimate moves slightly), then a shorter horizon.
      p.x_target += 1e-4;
      p.v_target += 1e-3;
      if (tick % 5 == 4) {
        p.x0 += p.dt * warm.v()(0);
        p.v_prev = warm.v()(0);
        p.T -= 1;
      }
    }
  }
}

TEST(qpAxisPlanner, SixAxesEqualTheStackedDenseProblem) {
  // Separability of eq:general_QP_formulation: six AxisPlannerQp solves = one stacked dense QP.
  std::mt19937 rng(23);
  std::vector<DenseProblem> parts;
  std::vector<AxisPlannerQp> axes(6, AxisPlannerQp(60));
  Eigen::VectorXd v_all(6 * 40);
  double cost = 0.0;
  for (int a = 0; a < 6; ++a) {
    const AxisPlannerProblem p = random_planner_problem(rng, 40);
    ASSERT_EQ(axes[static_cast<std::size_t>(a)].solve(p), Status::optimal);
    v_all.segment(40 * a, 40) = axes[static_cast<std::size_t>(a)].v();
    cost += axes[static_cast<std::size_t>(a)].cost();
    parts.push_back(axis_planner_dense_form(p));
  }
  const DenseProblem all = stack_block_diagonal(parts);
  DenseQp dense(240, static_cast<int>(all.A.rows()));
  test::load(dense, to_test_problem(all));
  ASSERT_EQ(dense.solve(), Status::optimal);
  EXPECT_LT((v_all - Eigen::VectorXd(dense.x())).lpNorm<Eigen::Infinity>(), 1e-8);
  EXPECT_NEAR(dense.info().objective + all.constant, cost, 1e-9);
}

TEST(qpAxisPlanner, InvalidAndInfeasible) {
  AxisPlannerQp planner(50);
  AxisPlannerProblem p;
  p.T = 51;
  EXPECT_EQ(planner.solve(p), Status::invalid_input);
  p.T = 10;
  p.rho = 0.0;
  EXPECT_EQ(planner.solve(p), Status::invalid_input);
  p.rho = 1e-3;
  p.v_max = 1.0;
  p.a_max = 6.0;
  p.x_target = 1.0;  // 1 m in 0.1 s at |v| <= 1 m/s: unreachable
  EXPECT_EQ(planner.solve(p), Status::infeasible);
}

}  // namespace
}  // namespace imacatch::qp
