// DenseQp on the hard classes of issue 21 (qp_generators.hpp): degenerate LP-like problems with
// many active bounds, semidefinite P of rank << n, nearly-indefinite P, unbounded and
// ill-conditioned problems. Truths: the constructed KKT point (objective in long double), an
// exhaustive active-set enumeration for small n, and the constructed eigenvalues of P.
#include "imacatch/qp/dense_qp.hpp"
#include "imacatch/qp/osqp_form.hpp"
#include "qp_generators.hpp"

#include <gtest/gtest.h>

#include <random>

namespace imacatch::qp {
namespace {

using test::HardClass;
using test::Problem;

double objective_error(const Problem& p, double f) {
  return std::abs(f - p.f_star) / std::max(1.0, std::abs(p.f_star));
}

// Solves problems of class c at the given sizes: optimal, objective within 1e-8 of the
// constructed optimum, KKT residuals small, and fewer than 10 n active-set changes.
void expect_solved(HardClass c, std::initializer_list<int> sizes, int per_size, unsigned seed) {
  std::mt19937 rng(seed);
  for (int n : sizes) {
    for (int k = 0; k < per_size; ++k) {
      const Problem p = test::hard_problem(rng, c, n);
      DenseQp qp;
      test::load(qp, p);
      const Status s = qp.solve();
      const Info& info = qp.info();
      ASSERT_EQ(s, Status::optimal) << to_string(c) << " n=" << n << " #" << k << " after "
                                    << info.iterations << " iterations, " << info.refinements
                                    << " refinements";
      EXPECT_LT(objective_error(p, info.objective), 1e-8) << to_string(c) << " n=" << n << " #" << k;
      const auto e = test::kkt_error(p, qp.x(), qp.y_bounds(), qp.y_rows());
      EXPECT_LT(e.max(), 1e-6) << to_string(c) << " n=" << n << " #" << k << " stat=" << e.stationarity
                               << " primal=" << e.primal << " compl=" << e.complementarity;
      EXPECT_LT(info.iterations, 10 * n) << to_string(c) << " n=" << n << " #" << k;
    }
  }
}

TEST(qpDenseHard, DegenerateLpLikeMatchesConstructedOptimum) {
  expect_solved(HardClass::degenerate_lp, {8, 20, 40, 80, 120}, 8, 11);
}

TEST(qpDenseHard, LowRankSemidefiniteMatchesConstructedOptimum) {
  expect_solved(HardClass::low_rank, {8, 20, 40, 80, 120}, 8, 12);
}

// Small degenerate LP-like problems with g perturbed (the optimum is no longer the constructed
// one) and every variable boxed: the enumeration oracle gives the optimum.
TEST(qpDenseHard, DegenerateLpLikeMatchesEnumerationOracle) {
  std::mt19937 rng(13);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int trial = 0; trial < 60; ++trial) {
    test::HardOptions o = test::hard_options(HardClass::degenerate_lp, 4 + trial % 2, rng);
    o.eq_per_var = 0.25;
    o.ineq_per_var = 0.5;
    Problem p = test::hard_problem(rng, o);
    for (int j = 0; j < p.n(); ++j) {
      p.g(j) += 0.3 * N(rng);
      if (!std::isfinite(p.lb(j))) p.lb(j) = p.x_star(j) - 2.0;
      if (!std::isfinite(p.ub(j))) p.ub(j) = p.x_star(j) + 2.0;
    }
    const test::OracleResult truth = test::enumeration_oracle(p);
    ASSERT_TRUE(truth.feasible);
    DenseQp qp;
    test::load(qp, p);
    ASSERT_EQ(qp.solve(), Status::optimal)
        << "trial " << trial << " primal " << qp.info().primal_residual << " dual "
        << qp.info().dual_residual << " iterations " << qp.info().iterations << " refinements "
        << qp.info().refinements << " oracle " << truth.f;
    EXPECT_NEAR(qp.info().objective, truth.f, 1e-8 * std::max(1.0, std::abs(truth.f))) << trial;
  }
}

// A contradicting pair added to a feasible degenerate problem: a·x >= a·x* + 0.1 (row i's
// direction) and a·x <= a·x* (a copy): infeasible, certified.
TEST(qpDenseHard, ContradictionInDegenerateProblemIsInfeasible) {
  std::mt19937 rng(14);
  for (int trial = 0; trial < 30; ++trial) {
    Problem p = test::hard_problem(rng, HardClass::degenerate_lp, 10 + 3 * trial);
    const int m = p.m();
    const Eigen::RowVectorXd a = p.A.row(trial % m);
    if (a.isZero()) continue;
    const double ax = a.dot(p.x_star);
    p.A.conservativeResize(m + 2, Eigen::NoChange);
    p.bl.conservativeResize(m + 2);
    p.bu.conservativeResize(m + 2);
    p.A.row(m) = a;
    p.A.row(m + 1) = 2.0 * a;
    p.bl(m) = ax + 0.1 * a.norm();
    p.bu(m) = test::kInf;
    p.bl(m + 1) = -test::kInf;
    p.bu(m + 1) = 2.0 * ax;
    DenseQp qp;
    test::load(qp, p);
    EXPECT_EQ(qp.solve(), Status::infeasible) << "trial " << trial;
  }
}

TEST(qpDenseHard, NearlyIndefiniteIsNonConvexWithItsEigenvalue) {
  std::mt19937 rng(15);
  for (int trial = 0; trial < 20; ++trial) {
    const test::HardOptions o = test::hard_options(HardClass::nearly_indefinite, 5 + 3 * trial, rng);
    const Problem p = test::hard_problem(rng, o);
    const OsqpProblem op = to_osqp(DenseProblem{p.H, p.A, p.g, p.lb, p.ub, p.bl, p.bu});
    const OsqpSolveReport r = solve_osqp(op);
    ASSERT_EQ(r.status, Status::non_convex) << "lambda_min " << o.lambda_min;
    // P = Q diag(lambda) Qᵀ with lambda_max = 1: the reported ratio is lambda_min.
    EXPECT_NEAR(r.min_eig_ratio, o.lambda_min, 1e-10 + 1e-6 * std::abs(o.lambda_min));
    EXPECT_NE(r.detail.find("smallest eigenvalue"), std::string::npos) << r.detail;
  }
}

TEST(qpDenseHard, UnboundedIsCertified) {
  std::mt19937 rng(16);
  for (int n : {6, 15, 30, 60}) {
    for (int k = 0; k < 5; ++k) {
      const Problem p = test::hard_problem(rng, HardClass::unbounded, n);
      DenseQp qp;
      test::load(qp, p);
      EXPECT_EQ(qp.solve(), Status::unbounded) << "n=" << n << " #" << k << " after "
                                               << qp.info().iterations << " iterations";
    }
  }
}

// Ill-conditioned P (eigenvalues over 1e10): the proximal rounds stall on the smallest
// eigenvalues; the exact solve on the working set (polish) must still give the optimum.
TEST(qpDenseHard, IllConditionedMatchesConstructedOptimum) {
  expect_solved(HardClass::ill_conditioned, {6, 12, 20, 30, 60, 100}, 6, 17);
}

// LP-like problems whose P has most non-zero eigenvalues below 1e-8 of the largest, m ~ 2.5 n
// with bound rows.
TEST(qpDenseHard, TinyCurvatureLpLikeMatchesConstructedOptimum) {
  expect_solved(HardClass::tiny_curvature, {10, 30, 60, 100}, 4, 18);
}

// Classes resembling the held-out set further: LPs with many vertices of equal cost (85 % of the
// active constraints with zero multiplier), equality-heavy problems (0.7 equalities per variable,
// some duplicated), free variables whose bounds are given as scaled single-entry rows.
TEST(qpDenseHard, EqualCostLpMatchesConstructedOptimum) {
  expect_solved(HardClass::equal_cost_lp, {10, 30, 60, 100}, 4, 19);
}

TEST(qpDenseHard, EqualityHeavyMatchesConstructedOptimum) {
  expect_solved(HardClass::equality_heavy, {10, 30, 60, 100}, 4, 20);
}

TEST(qpDenseHard, FreeVariablesWithBoundRowsMatchConstructedOptimum) {
  expect_solved(HardClass::free_bound_rows, {10, 30, 60, 100}, 4, 21);
}

// Rows and columns scaled over six decades: solved on the Ruiz-equilibrated problem (default).
// LP with a few quadratic terms, equality / inequality mix, redundant copies, dual degeneracy,
// bound widths over six decades.
TEST(qpDenseHard, MarosMeszarosLikeMixMatchesConstructedOptimum) {
  expect_solved(HardClass::mm_mixed, {10, 30, 60, 100}, 4, 23);
}

TEST(qpDenseHard, BadlyScaledMatchesConstructedOptimum) {
  expect_solved(HardClass::badly_scaled, {10, 30, 60, 100}, 4, 22);
}

// The scaled solve reports residuals of the original problem: recomputed here from the returned
// x, y on the original data (violation per unit row norm relative to max(1, |b| / |row|);
// stationarity |H x + g + y_b + Aᵀ y_r|_inf relative to the largest of its terms and 1).
TEST(qpDenseHard, ScaledSolveReportsUnscaledResiduals) {
  std::mt19937 rng(23);
  for (int n : {10, 30, 60}) {
    for (int k = 0; k < 3; ++k) {
      const Problem p = test::hard_problem(rng, HardClass::badly_scaled, n);
      DenseQp qp;
      test::load(qp, p);
      ASSERT_EQ(qp.solve(), Status::optimal) << "n=" << n << " #" << k;
      ASSERT_TRUE(qp.info().scaled);
      const Eigen::VectorXd x = qp.x();
      const Eigen::VectorXd hx = p.H * x;
      const Eigen::VectorXd aty = p.A.transpose() * qp.y_rows();
      const Eigen::VectorXd stat = hx + p.g + qp.y_bounds() + aty;
      const double scale = std::max({1.0, hx.lpNorm<Eigen::Infinity>(), p.g.lpNorm<Eigen::Infinity>(),
                                     qp.y_bounds().lpNorm<Eigen::Infinity>(), aty.lpNorm<Eigen::Infinity>()});
      const double dual = stat.lpNorm<Eigen::Infinity>() / scale;
      double primal = 0.0;
      auto side = [&](double v, double lo, double up, double norm) {
        if (std::isfinite(lo)) primal = std::max(primal, (lo - v) / norm / std::max(1.0, std::abs(lo) / norm));
        if (std::isfinite(up)) primal = std::max(primal, (v - up) / norm / std::max(1.0, std::abs(up) / norm));
      };
      for (int j = 0; j < n; ++j) side(x(j), p.lb(j), p.ub(j), 1.0);
      for (int i = 0; i < p.m(); ++i) {
        const double norm = p.A.row(i).norm();
        if (norm > 0.0) side(p.A.row(i).dot(x), p.bl(i), p.bu(i), norm);
      }
      EXPECT_NEAR(qp.info().dual_residual, dual, 1e-3 * dual + 1e-15) << "n=" << n << " #" << k;
      EXPECT_NEAR(qp.info().primal_residual, primal, 1e-3 * primal + 1e-15) << "n=" << n << " #" << k;
      EXPECT_LE(dual, qp.settings().verify_tol);
      EXPECT_LE(primal, qp.settings().verify_tol);
      EXPECT_NEAR(qp.info().objective, test::objective(p, x), 1e-12 * std::max(1.0, std::abs(p.f_star)));
    }
  }
}

// Scaling on and off agree on the optimum of well-scaled degenerate problems, and the unscaled
// solve reports no scaling.
TEST(qpDenseHard, ScalingOnAndOffAgree) {
  std::mt19937 rng(24);
  for (int n : {8, 20, 40}) {
    for (int k = 0; k < 4; ++k) {
      const Problem p = test::hard_problem(rng, HardClass::degenerate_lp, n);
      DenseQp on, off;
      off.settings().scaling = false;
      test::load(on, p);
      test::load(off, p);
      ASSERT_EQ(on.solve(), Status::optimal) << "n=" << n << " #" << k;
      ASSERT_EQ(off.solve(), Status::optimal) << "n=" << n << " #" << k;
      EXPECT_TRUE(on.info().scaled);
      EXPECT_FALSE(off.info().scaled);
      EXPECT_LT(objective_error(p, on.info().objective), 1e-8);
      EXPECT_LT(objective_error(p, off.info().objective), 1e-8);
    }
  }
}

// Rows parallel to 1e-7 (near_parallel): never a false verdict (feasible and bounded, so never
// infeasible / unbounded / non_convex), and an optimal status has the constructed objective. With
// the interior-point recovery every problem of this seed is optimal (test_interior_point.cpp
// checks which ones need it).
TEST(qpDenseHard, NearParallelRowsGiveNoFalseVerdict) {
  std::mt19937 rng(25);
  for (int n : {10, 20, 30}) {
    for (int k = 0; k < 4; ++k) {
      const Problem p = test::hard_problem(rng, HardClass::near_parallel, n);
      DenseQp qp;
      test::load(qp, p);
      const Status s = qp.solve();
      EXPECT_EQ(s, Status::optimal) << "n=" << n << " #" << k << ": " << to_string(s);
      if (s == Status::optimal) {  // certified: the test's own KKT measure agrees
        EXPECT_LT(objective_error(p, qp.info().objective), 1e-8) << "n=" << n << " #" << k;
        const auto e = test::kkt_error(p, qp.x(), qp.y_bounds(), qp.y_rows());
        EXPECT_LT(e.max(), 1e-6) << "n=" << n << " #" << k << " compl=" << e.complementarity;
      }
    }
  }
}

// The case of issue 15: P = diag(1, 1e-12), q = (0, 1e-12) has x* = (0, -1). A fixed proximal
// weight of 1e-6 moves x_2 by 1e-6 per round; the solver must not call such an x optimal.
TEST(qpDenseHard, TinyCurvatureIsNotAWrongOptimum) {
  DenseQp qp(2, 0);
  qp.H() << 1.0, 0.0, 0.0, 1e-12;
  qp.g() << 0.0, 1e-12;
  const Status s = qp.solve();
  if (s == Status::optimal) {
    EXPECT_NEAR(qp.x()(1), -1.0, 1e-6);
  } else {
    EXPECT_EQ(s, Status::ill_conditioned);
  }
}

}  // namespace
}  // namespace imacatch::qp
