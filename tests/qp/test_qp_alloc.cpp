// Real-time shape: zero heap allocations across 10,000 warm solves of DenseQp (definite and
// semidefinite H, with and without the Ruiz scaling, H touched every 100 solves), of the 3-level HQP, and across receding-horizon AxisPlannerQp solves.
#include "alloc_counter.hpp"
#include "imacatch/qp/axis_planner_qp.hpp"
#include "imacatch/qp/hqp.hpp"
#include "imacatch/qp/interior_point.hpp"
#include "qp_generators.hpp"
#include "qp_test_utils.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace imacatch::qp {
namespace {

void dense_no_alloc(int rank, bool scaling) {
  std::mt19937 rng(41);
  test::GenOptions o;
  o.n = 20;
  o.m = 30;
  o.rank = rank;
  const test::Problem p = test::random_problem(rng, o);
  DenseQp qp;
  qp.settings().scaling = scaling;
  test::load(qp, p);
  ASSERT_EQ(qp.solve(), Status::optimal);
  ASSERT_EQ(qp.info().scaled, scaling);
  int not_optimal = 0;
  imacatch::test::AllocationScope scope;
  for (int it = 0; it < 10000; ++it) {
    for (int j = 0; j < p.n(); ++j) qp.g()(j) = p.g(j) + 0.05 * std::sin(0.01 * it + j);
    if (it % 100 == 0) qp.H();  // also re-factorise now and then
    if (qp.solve() != Status::optimal) ++not_optimal;
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(not_optimal, 0);
}

// The interior-point recovery allocates nothing either: a problem with rows parallel to 1e-7
// that the active-set iteration leaves iteration_limit (seed 27, n = 20, the first problem).
TEST(qpAllocations, DenseQpInteriorPointRecovery) {
  std::mt19937 rng(27);
  test::Problem p;  // the fifth problem of the seed: four of n = 10 come first
  for (int k = 0; k < 5; ++k) p = test::hard_problem(rng, test::HardClass::near_parallel, k < 4 ? 10 : 20);
  DenseQp qp;
  test::load(qp, p);
  Status s;
  {
    imacatch::test::AllocationScope scope;
    s = qp.solve();
    EXPECT_EQ(scope.count(), 0u);
  }
  EXPECT_EQ(s, Status::optimal);
  EXPECT_TRUE(qp.info().interior_point);
}

// The crossover (the face refinement and its NNLS, both in long double) allocates nothing: a
// problem with rows parallel to 1e-7 (seed 3, the first of n = 30), crossover after the solve.
TEST(qpAllocations, InteriorPointCrossover) {
  std::mt19937 rng(3);
  test::Problem p;
  for (int k = 0; k < 4; ++k) p = test::hard_problem(rng, test::HardClass::near_parallel, k < 3 ? 10 : 30);
  const QpView view{p.H, p.g, p.lb, p.ub, p.A, p.bl, p.bu};
  InteriorPointQp ipm(p.n(), p.m());
  ipm.solve(view);
  bool converged = false;
  {
    imacatch::test::AllocationScope scope;
    converged = ipm.crossover(view, 1e-7);
    EXPECT_EQ(scope.count(), 0u);
  }
  EXPECT_TRUE(converged);
}

TEST(qpAllocations, DenseQpWarmSolves) { dense_no_alloc(-1, false); }
TEST(qpAllocations, DenseQpSemidefiniteWarmSolves) { dense_no_alloc(12, false); }
TEST(qpAllocations, DenseQpScaledWarmSolves) { dense_no_alloc(-1, true); }
TEST(qpAllocations, DenseQpScaledSemidefiniteWarmSolves) { dense_no_alloc(12, true); }

TEST(qpAllocations, HqpWarmSolves) {
  const int n = 7;
  Eigen::MatrixXd J(6, n);
  std::mt19937 rng(42);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < n; ++j) J(i, j) = 0.3 * N(rng);
  HierarchicalQp stack(n, 3 * n);
  for (int b = 0; b < 3; ++b) stack.C().middleRows(b * n, n).setIdentity();
  stack.cl().setConstant(-1.0);
  stack.cu().setConstant(1.0);
  stack.add_level("clik").task(J, Eigen::VectorXd::Zero(6));
  stack.add_level("dim").task(Eigen::RowVectorXd::Ones(n), Eigen::VectorXd::Zero(1));
  stack.add_level("regularisation").regularisation(1.0);
  stack.setup();
  HqpLevel& clik = stack.level(0);
  ASSERT_EQ(stack.solve(), Status::optimal);
  int not_optimal = 0;
  imacatch::test::AllocationScope scope;
  for (int it = 0; it < 10000; ++it) {
    const double t = 1e-3 * it;
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < n; ++j) clik.A()(i, j) = J(i, j) * (1.0 + 0.1 * std::sin(t + i + j));
      clik.b()(i) = 0.8 * std::sin(2.0 * t + i);  // sometimes beyond the limits
    }
    stack.cl().segment(2 * n, n).setConstant(-0.5 - 0.3 * std::cos(t));
    if (stack.solve() != Status::optimal) ++not_optimal;
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(not_optimal, 0);
}

TEST(qpAllocations, AxisPlannerRecedingHorizon) {
  AxisPlannerQp planner(100);
  AxisPlannerProblem p;
  p.T = 60;
  p.v_max = 1.0;
  p.a_max = 6.0;
  p.x0 = 0.47;
  p.x_target = 0.35;
  p.v_target = -2.5;
  p.x_min = 0.2;
  p.x_max = 0.8;
  ASSERT_EQ(planner.solve(p), Status::optimal);
  int not_optimal = 0;
  imacatch::test::AllocationScope scope;
  for (int it = 0; it < 2000; ++it) {
    p.T = 60 - (it % 200) / 10;  // horizon shrinks every 10 solves (60 .. 41)
    p.x_target = 0.35 + 1e-4 * (it % 7);
    if (planner.solve(p) != Status::optimal) ++not_optimal;
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(not_optimal, 0);
}

}  // namespace
}  // namespace imacatch::qp
