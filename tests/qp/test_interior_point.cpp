// InteriorPointQp (the recovery method of DenseQp, issue 21) against closed-form optima and the
// constructed optima of the generators (qp_generators.hpp), and DenseQp's recovery of rows
// parallel to 1e-7, which the active-set iteration alone leaves ill_conditioned or capped.
#include "imacatch/qp/dense_qp.hpp"
#include "imacatch/qp/interior_point.hpp"
#include "qp_generators.hpp"

#include <gtest/gtest.h>

#include <random>

namespace imacatch::qp {
namespace {

using test::HardClass;
using test::Problem;

QpView view_of(const Problem& p) { return QpView{p.H, p.g, p.lb, p.ub, p.A, p.bl, p.bu}; }

double objective_error(const Problem& p, double f) {
  return std::abs(f - p.f_star) / std::max(1.0, std::abs(p.f_star));
}

// min 1/2 (x - 1)^2 s.t. x <= 0.5: x = 0.5, multiplier 0.5 on the upper side (OSQP sign > 0).
TEST(qpInteriorPoint, ActiveUpperBound) {
  Eigen::MatrixXd H(1, 1), A(0, 1);
  H << 1.0;
  Eigen::VectorXd g(1), lb(1), ub(1), bl(0), bu(0);
  g << -1.0;
  lb << -kInfinity;
  ub << 0.5;
  InteriorPointQp ip(1, 0);
  ASSERT_EQ(ip.solve(QpView{H, g, lb, ub, A, bl, bu}), Status::optimal);
  EXPECT_NEAR(ip.x()[0], 0.5, 1e-10);
  EXPECT_NEAR(ip.y_bounds()[0], 0.5, 1e-10);
}

// min x1^2 + x2^2 s.t. x1 + x2 = 1 (twice: a redundant equality), x1 - x2 >= -2 (inactive):
// x = (0.5, 0.5), the equality multipliers sum to -1.
TEST(qpInteriorPoint, RedundantEqualities) {
  Eigen::MatrixXd H = 2.0 * Eigen::MatrixXd::Identity(2, 2), A(3, 2);
  A << 1.0, 1.0, 1.0, 1.0, 1.0, -1.0;
  Eigen::VectorXd g = Eigen::VectorXd::Zero(2), lb = Eigen::VectorXd::Constant(2, -kInfinity);
  Eigen::VectorXd ub = Eigen::VectorXd::Constant(2, kInfinity), bl(3), bu(3);
  bl << 1.0, 1.0, -2.0;
  bu << 1.0, 1.0, kInfinity;
  InteriorPointQp ip(2, 3);
  ASSERT_EQ(ip.solve(QpView{H, g, lb, ub, A, bl, bu}), Status::optimal);
  EXPECT_NEAR(ip.x()[0], 0.5, 1e-10);
  EXPECT_NEAR(ip.x()[1], 0.5, 1e-10);
  EXPECT_NEAR(ip.y_rows()[0] + ip.y_rows()[1], -1.0, 1e-9);
  EXPECT_NEAR(ip.y_rows()[2], 0.0, 1e-9);
}

// A workspace larger than the problem (DenseQp passes leading blocks, as the planner axes do):
// the same steps and point as a workspace of the problem's own size, crossover included.
TEST(qpInteriorPoint, LargerWorkspaceGivesTheSameSolve) {
  std::mt19937 rng(27);
  for (int k = 0; k < 4; ++k) {
    const Problem p = test::hard_problem(rng, HardClass::near_parallel, 10 + 5 * k);
    InteriorPointQp exact(p.n(), p.m()), larger(p.n() + 7, p.m() + 11);
    const Status s = exact.solve(view_of(p));
    ASSERT_EQ(larger.solve(view_of(p)), s) << "#" << k;
    EXPECT_EQ(larger.info().iterations, exact.info().iterations) << "#" << k;
    EXPECT_LT((larger.x() - exact.x()).cwiseAbs().maxCoeff(), 1e-12) << "#" << k;
    ASSERT_EQ(larger.crossover(view_of(p), 1e-7), exact.crossover(view_of(p), 1e-7));
    EXPECT_LT((larger.y_rows() - exact.y_rows()).cwiseAbs().maxCoeff(), 1e-12) << "#" << k;
    EXPECT_LT((larger.y_bounds() - exact.y_bounds()).cwiseAbs().maxCoeff(), 1e-12) << "#" << k;
  }
}

// Generator classes (unscaled data, as they come): an optimal status has the constructed
// objective to 1e-8 and the test's own KKT measure below 1e-6; a status that is not optimal is
// ill_conditioned (round-off stalled the last steps) with the point still within 1e-6. Most end
// optimal.
TEST(qpInteriorPoint, GeneratorClassesMatchTheConstructedOptimum) {
  std::mt19937 rng(31);
  int optimal = 0, total = 0;
  for (HardClass c : {HardClass::low_rank, HardClass::equality_heavy, HardClass::degenerate_lp,
                      HardClass::free_bound_rows}) {
    for (int n : {10, 30}) {
      for (int k = 0; k < 3; ++k) {
        const Problem p = test::hard_problem(rng, c, n);
        InteriorPointQp ip(p.n(), p.m());
        const Status s = ip.solve(view_of(p));
        const auto e = test::kkt_error(p, ip.x(), ip.y_bounds(), ip.y_rows());
        const double err = objective_error(p, ip.info().objective);
        ++total;
        if (s == Status::optimal) {
          ++optimal;
          EXPECT_LT(err, 1e-8) << to_string(c) << " n=" << n << " #" << k;
          EXPECT_LT(e.max(), 1e-6) << to_string(c) << " n=" << n << " #" << k;
        } else {
          EXPECT_EQ(s, Status::ill_conditioned) << to_string(c) << " n=" << n << " #" << k;
          EXPECT_LT(err, 1e-6) << to_string(c) << " n=" << n << " #" << k;
        }
      }
    }
  }
  EXPECT_GE(2 * optimal, total);
}

// Rows parallel to 1e-7: with the recovery, all 36 of these problems are certified optimal at
// the constructed objective (measured; 35 before the crossover's face refinement), 9 of them
// only through the interior point (the active-set iteration alone ends ill_conditioned or
// iteration_limit on those); none is given a false verdict (feasible and bounded: never
// infeasible / unbounded / non_convex).
TEST(qpInteriorPoint, DenseQpRecoversNearParallelRows) {
  int recovered = 0, not_optimal = 0;
  for (unsigned seed : {25u, 26u, 27u}) {
    std::mt19937 rng(seed);
    for (int n : {10, 20, 30}) {
      for (int k = 0; k < 4; ++k) {
        const Problem p = test::hard_problem(rng, HardClass::near_parallel, n);
        DenseQp qp, active_set_only;
        active_set_only.settings().interior_point = false;
        test::load(qp, p);
        test::load(active_set_only, p);
        const Status s = qp.solve();
        const Status alone = active_set_only.solve();
        if (s != Status::optimal) {
          ++not_optimal;
          EXPECT_TRUE(s == Status::ill_conditioned || s == Status::iteration_limit)
              << "seed " << seed << " n=" << n << " #" << k << ": " << to_string(s);
          continue;
        }
        EXPECT_LT(objective_error(p, qp.info().objective), 1e-8) << "seed " << seed << " n=" << n;
        const auto e = test::kkt_error(p, qp.x(), qp.y_bounds(), qp.y_rows());
        EXPECT_LT(e.max(), 1e-6) << "seed " << seed << " n=" << n << " #" << k;
        if (qp.info().interior_point) {
          ++recovered;
          EXPECT_GT(qp.info().ipm_iterations, 0);
          EXPECT_TRUE(alone == Status::ill_conditioned || alone == Status::iteration_limit)
              << "seed " << seed << " n=" << n << " #" << k << ": " << to_string(alone);
        } else {
          EXPECT_EQ(alone, Status::optimal);
        }
      }
    }
  }
  EXPECT_GE(recovered, 6);
  EXPECT_EQ(not_optimal, 0);
}

// Larger problems with rows parallel to 1e-7 (seeds 3 and 4, n = 30 and 60): every one is
// certified optimal at the constructed objective, 10 of the 12 through the interior point and
// its face crossover (measured; worst objective error 4.5e-10). Before the crossover moved x onto
// its face in long double (multipliers alone, by NNLS in double at the interior point's x), 3 of
// these 12 ended ill_conditioned or iteration_limit.
TEST(qpInteriorPoint, DenseQpSolvesLargerNearParallelProblems) {
  for (unsigned seed : {3u, 4u}) {
    std::mt19937 rng(seed);
    for (int n : {30, 60}) {
      for (int k = 0; k < 3; ++k) {
        const Problem p = test::hard_problem(rng, HardClass::near_parallel, n);
        DenseQp qp;
        test::load(qp, p);
        const Status s = qp.solve();
        ASSERT_EQ(s, Status::optimal) << "seed " << seed << " n=" << n << " #" << k << ": " << to_string(s);
        EXPECT_LT(objective_error(p, qp.info().objective), 1e-8) << "seed " << seed << " n=" << n;
        const auto e = test::kkt_error(p, qp.x(), qp.y_bounds(), qp.y_rows());
        EXPECT_LT(e.max(), 1e-6) << "seed " << seed << " n=" << n << " #" << k;
      }
    }
  }
}

// A problem whose interior point stops 1.6e-3 off in the objective (rows parallel to 1e-7,
// n = 100: the first near_parallel problem of n = 100 in bench/qp/qp_generator_report 3 100 3):
// the crossover's first face is wrong and its least squares leaves a residual; releasing the
// sides without a positive multiplier reaches the optimum (measured: objective error 2.3e-10).
// Without the release it ended iteration_limit.
TEST(qpInteriorPoint, DenseQpRecoversAFarInteriorPointByReleasingSides) {
  std::mt19937 rng(3);  // the report's generation order: every class before near_parallel
  const HardClass before[] = {HardClass::degenerate_lp, HardClass::low_rank,
                              HardClass::ill_conditioned, HardClass::nearly_indefinite,
                              HardClass::unbounded, HardClass::tiny_curvature,
                              HardClass::equal_cost_lp, HardClass::badly_scaled};
  for (HardClass c : before) {
    for (int n : {10, 30, 60, 100}) {
      for (int k = 0; k < 3; ++k) test::hard_problem(rng, c, n);
    }
  }
  for (int n : {10, 30, 60}) {
    for (int k = 0; k < 3; ++k) test::hard_problem(rng, HardClass::near_parallel, n);
  }
  const Problem p = test::hard_problem(rng, HardClass::near_parallel, 100);
  DenseQp qp;
  test::load(qp, p);
  ASSERT_EQ(qp.solve(), Status::optimal);
  EXPECT_TRUE(qp.info().interior_point);
  EXPECT_LT(objective_error(p, qp.info().objective), 1e-8);
  EXPECT_LT(test::kkt_error(p, qp.x(), qp.y_bounds(), qp.y_rows()).max(), 1e-6);
}

}  // namespace
}  // namespace imacatch::qp
