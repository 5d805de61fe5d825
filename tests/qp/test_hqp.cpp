// HierarchicalQp: strict priority (lower levels never change a higher level's optimal residual),
// equality stacks equal the classical null-space projection solution, feasible stacks meet every
// task, inequality tasks with slacks.
#include "imacatch/qp/hqp.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <iostream>
#include <random>

namespace imacatch::qp {
namespace {

struct LevelData {
  Eigen::MatrixXd A, C;
  Eigen::VectorXd b, lo, hi;
};

struct StackData {
  int n = 7;
  Eigen::VectorXd lb, ub, cl, cu;
  Eigen::MatrixXd Cs;
  std::vector<LevelData> levels;
};

Eigen::MatrixXd randn(std::mt19937& rng, int r, int c) {
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::MatrixXd M(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) M(i, j) = N(rng);
  return M;
}

StackData random_stack(std::mt19937& rng, bool constrained, bool with_inequalities) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  StackData s;
  s.n = std::uniform_int_distribution<int>(3, 10)(rng);
  const int n = s.n;
  const int m = constrained ? std::uniform_int_distribution<int>(0, n)(rng) : 0;
  s.lb.resize(n);
  s.ub.resize(n);
  for (int j = 0; j < n; ++j) {
    s.lb(j) = constrained ? -0.2 - U(rng) : -std::numeric_limits<double>::infinity();
    s.ub(j) = constrained ? 0.2 + U(rng) : std::numeric_limits<double>::infinity();
  }
  s.Cs = randn(rng, m, n);
  s.cl = -0.1 - randn(rng, m, 1).array().abs();
  s.cu = 0.1 + randn(rng, m, 1).array().abs();
  const int levels = std::uniform_int_distribution<int>(1, 4)(rng);
  for (int k = 0; k < levels; ++k) {
    LevelData l;
    const int rows = std::uniform_int_distribution<int>(1, std::max(1, n / 2))(rng);
    l.A = randn(rng, rows, n);
    l.b = 2.0 * randn(rng, rows, 1);
    const int ineq = with_inequalities ? std::uniform_int_distribution<int>(0, 2)(rng) : 0;
    l.C = randn(rng, ineq, n);
    l.lo = 0.5 + randn(rng, ineq, 1).array().abs();
    l.hi = l.lo.array() + 0.3;
    if (with_inequalities && k > 0 && U(rng) < 0.3) {  // a pure inequality level
      l.A.resize(0, n);
      l.b.resize(0);
      if (ineq == 0) {
        l.C = randn(rng, 1, n);
        l.lo = Eigen::VectorXd::Constant(1, 0.7);
        l.hi = Eigen::VectorXd::Constant(1, 2.0);
      }
    }
    s.levels.push_back(l);
  }
  return s;
}

// Builds a stack with the first `count` levels of s, plus a final regularisation level.
HierarchicalQp build(const StackData& s, int count, bool regularise = true) {
  HierarchicalQp h(s.n, static_cast<int>(s.Cs.rows()));
  h.lb() = s.lb;
  h.ub() = s.ub;
  h.C() = s.Cs;
  h.cl() = s.cl;
  h.cu() = s.cu;
  for (int k = 0; k < count; ++k) {
    const LevelData& l = s.levels[static_cast<std::size_t>(k)];
    auto& level = h.add_level("level" + std::to_string(k));
    if (l.A.rows() > 0) level.task(l.A, l.b);
    if (l.C.rows() > 0) level.inequality(l.C, l.lo, l.hi);
  }
  if (regularise) h.add_level("regularisation").regularisation(1.0);
  h.setup();
  return h;
}

TEST(qpHqp, LowerLevelsNeverChangeHigherResiduals) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 150; ++trial) {
    const StackData s = random_stack(rng, trial % 4 != 0, trial % 2 == 0);
    const int L = static_cast<int>(s.levels.size());
    HierarchicalQp full = build(s, L);
    ASSERT_EQ(full.solve(), Status::optimal) << "trial " << trial;
    const Eigen::VectorXd x = full.x();
    for (int k = 0; k < L; ++k) {
      HierarchicalQp upto = build(s, k + 1, false);
      ASSERT_EQ(upto.solve(), Status::optimal);
      const LevelData& l = s.levels[static_cast<std::size_t>(k)];
      const HqpLevel& alone = upto.level(k);
      const HqpLevel& within = full.level(k);
      // Optimal residual / slack of level k are unique: lower levels must not change them.
      EXPECT_LT((alone.residual() - within.residual()).lpNorm<Eigen::Infinity>(), 1e-9)
          << "trial " << trial << " level " << k;
      EXPECT_LT((alone.slack() - within.slack()).lpNorm<Eigen::Infinity>(), 1e-9)
          << "trial " << trial << " level " << k;
      // ... and the final x keeps them.
      if (l.A.rows() > 0) {
        EXPECT_LT((l.A * x - l.b - alone.residual()).lpNorm<Eigen::Infinity>(), 1e-9)
            << "trial " << trial << " level " << k;
      }
    }
    // Shared constraints hold.
    EXPECT_TRUE(((x - s.lb).array() >= -1e-9).all());
    EXPECT_TRUE(((s.ub - x).array() >= -1e-9).all());
    if (s.Cs.rows() > 0) {
      const Eigen::VectorXd cx = s.Cs * x;
      EXPECT_TRUE(((cx - s.cl).array() >= -1e-9).all());
      EXPECT_TRUE(((s.cu - cx).array() >= -1e-9).all());
    }
  }
}

Eigen::MatrixXd pinv(const Eigen::MatrixXd& M) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const double tol = 1e-10 * std::max(1.0, svd.singularValues().size() ? svd.singularValues()(0) : 0.0);
  Eigen::VectorXd inv = svd.singularValues();
  for (int i = 0; i < inv.size(); ++i) inv(i) = inv(i) > tol ? 1.0 / inv(i) : 0.0;
  return svd.matrixV().leftCols(inv.size()) * inv.asDiagonal() *
         svd.matrixU().leftCols(inv.size()).transpose();
}

TEST(qpHqp, EqualityStackEqualsNullSpaceProjection) {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 150; ++trial) {
    const StackData s = random_stack(rng, false, false);
    const int n = s.n;
    const int L = static_cast<int>(s.levels.size());
    // Classical recursion: x_k = x_{k-1} + (A_k N_{k-1})^+ (b_k - A_k x_{k-1}),
    // N_k = N_{k-1} - (A_k N_{k-1})^+ (A_k N_{k-1}); the final |x|^2 level adds nothing.
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    Eigen::MatrixXd N = Eigen::MatrixXd::Identity(n, n);
    for (const auto& l : s.levels) {
      const Eigen::MatrixXd AN = l.A * N;
      const Eigen::MatrixXd P = pinv(AN);
      x += P * (l.b - l.A * x);
      N -= P * AN;
    }
    HierarchicalQp h = build(s, L);
    ASSERT_EQ(h.solve(), Status::optimal);
    EXPECT_LT((Eigen::VectorXd(h.x()) - x).lpNorm<Eigen::Infinity>(), 1e-8) << "trial " << trial;
    if ((Eigen::VectorXd(h.x()) - x).lpNorm<Eigen::Infinity>() > 1e-8) {
      Eigen::MatrixXd N2 = Eigen::MatrixXd::Identity(n, n);
      for (const auto& l : s.levels) {
        const Eigen::MatrixXd AN = l.A * N2;
        Eigen::JacobiSVD<Eigen::MatrixXd> svd(AN);
        std::cerr << "sv " << svd.singularValues().transpose() << "\n";
        N2 -= pinv(AN) * AN;
      }
      for (int k = 0; k < L; ++k) std::cerr << "lvl " << k << " ref " << h.level(k).info().refinements << " it " << h.level(k).info().iterations << " reg " << h.level(k).info().regularized << "\n";
    }
  }
}

TEST(qpHqp, FeasibleStackMeetsEveryTask) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 100; ++trial) {
    StackData s = random_stack(rng, true, false);
    // Make all tasks simultaneously feasible at a small x_feas inside the shared constraints.
    const Eigen::VectorXd xf = 0.05 * randn(rng, s.n, 1);
    int rows = 0;
    for (auto& l : s.levels) {
      if (rows + l.A.rows() > s.n) {
        l.A.conservativeResize(std::max<Eigen::Index>(0, s.n - rows), Eigen::NoChange);
        l.b.conservativeResize(l.A.rows());
      }
      rows += static_cast<int>(l.A.rows());
      l.b = l.A * xf;
    }
    s.Cs.resize(0, s.n);
    s.cl.resize(0);
    s.cu.resize(0);
    HierarchicalQp h = build(s, static_cast<int>(s.levels.size()));
    ASSERT_EQ(h.solve(), Status::optimal);
    for (int k = 0; k < static_cast<int>(s.levels.size()); ++k) {
      const auto& l = s.levels[static_cast<std::size_t>(k)];
      EXPECT_LT((l.A * h.x() - l.b).lpNorm<Eigen::Infinity>(), 1e-9) << "trial " << trial;
    }
  }
}

TEST(qpHqp, InequalityTaskSlackAndPriority) {
  // x in R^2, |x_i| <= 1. Level 1: x1 + x2 >= 3 (infeasible: best slack 1 at x = (1,1)).
  // Level 2: x1 = 0 must not undo level 1, so x stays (1, 1).
  HierarchicalQp h(2);
  h.lb() << -1, -1;
  h.ub() << 1, 1;
  Eigen::MatrixXd C(1, 2);
  C << 1, 1;
  h.add_level("reach").inequality(C, Eigen::VectorXd::Constant(1, 3.0),
                                  Eigen::VectorXd::Constant(1, 1e30));
  Eigen::MatrixXd A(1, 2);
  A << 1, 0;
  h.add_level("centre").task(A, Eigen::VectorXd::Zero(1));
  h.add_level("regularisation").regularisation(1.0);
  h.setup();
  ASSERT_EQ(h.solve(), Status::optimal);
  EXPECT_NEAR(h.x()(0), 1.0, 1e-9);
  EXPECT_NEAR(h.x()(1), 1.0, 1e-9);
  EXPECT_NEAR(h.level(0).slack()(0), -1.0, 1e-9);  // C x - w = lo  =>  w = 2 - 3
  ASSERT_NE(h.level("centre"), nullptr);
  EXPECT_NEAR(h.level("centre")->residual()(0), 1.0, 1e-9);
}

}  // namespace
}  // namespace imacatch::qp
