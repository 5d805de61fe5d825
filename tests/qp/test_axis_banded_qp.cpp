// AxisBandedQp (structured path of the planner axis QP, eq:general_QP_formulation) against
// DenseQp on the dense velocity form: random instances cold and from arbitrary warm starts,
// receding-horizon re-plans of the VelocityMatchingPlanner on the hard 2-D throw and on
// randomised throws like the paper's, infeasible problems (left to the dense path).
#include "imacatch/planning/catch_target.hpp"
#include "imacatch/planning/reference_interpolator.hpp"
#include "imacatch/planning/velocity_matching_planner.hpp"
#include "imacatch/qp/axis_banded_qp.hpp"
#include "imacatch/qp/axis_planner_qp.hpp"
#include "axis_test_utils.hpp"

#include <gtest/gtest.h>

#include <random>

namespace imacatch::qp {
namespace {

AxisPlannerProblem random_problem(std::mt19937& rng, int T) {
  return test::random_planner_problem(rng, T, /*wide=*/true);
}

struct DenseReference {
  Eigen::VectorXd v;
  double cost = 0.0;
};

// The dense velocity form solved cold by DenseQp, its KKT conditions checked independently.
DenseReference dense_reference(const AxisPlannerProblem& p) {
  const DenseProblem d = axis_planner_dense_form(p);
  const test::Problem t = test::to_test_problem(d);
  DenseQp dense(p.T, static_cast<int>(d.A.rows()));
  test::load(dense, t);
  EXPECT_EQ(dense.solve(), Status::optimal);
  EXPECT_LT(test::kkt_error(t, dense.x(), dense.y_bounds(), dense.y_rows()).max(), 1e-8);
  return {dense.x(), dense.info().objective + d.constant};
}

// v meets every constraint of the dense form (to tol, in its own units).
double max_violation(const AxisPlannerProblem& p, const Eigen::VectorXd& v) {
  const DenseProblem d = axis_planner_dense_form(p);
  const Eigen::VectorXd Av = d.A * v;
  double worst = 0.0;
  for (int i = 0; i < v.size(); ++i) worst = std::max({worst, d.lb(i) - v(i), v(i) - d.ub(i)});
  for (int i = 0; i < Av.size(); ++i) worst = std::max({worst, d.bl(i) - Av(i), Av(i) - d.bu(i)});
  return worst;
}

void expect_same_optimum(const AxisPlannerProblem& p, const Eigen::VectorXd& v, double cost,
                         const char* what, int trial) {
  const DenseReference ref = dense_reference(p);
  EXPECT_LT((v - ref.v).lpNorm<Eigen::Infinity>(), 1e-8) << what << " trial " << trial;
  EXPECT_LT(max_violation(p, v), 1e-9) << what << " trial " << trial;
  EXPECT_NEAR(cost, ref.cost, 1e-10 * std::max(1.0, ref.cost)) << what << " trial " << trial;
}

TEST(qpAxisBanded, ColdSolvesEqualTheDenseSolver) {
  std::mt19937 rng(51);
  AxisBandedQp banded(150);
  banded.settings().max_iter = 2000;  // the method itself, without the fallback's budget
  for (int trial = 0; trial < 300; ++trial) {
    const int T = std::uniform_int_distribution<int>(2, 150)(rng);
    const AxisPlannerProblem p = random_problem(rng, T);
    banded.reset_warm_start();
    ASSERT_EQ(banded.solve(p), Status::optimal) << "trial " << trial << " T " << T;
    expect_same_optimum(p, banded.v(), banded.info().objective, "cold", trial);
  }
}

TEST(qpAxisBanded, AnyWarmStartGivesTheSameOptimum) {
  std::mt19937 rng(52);
  std::uniform_int_distribution<int> side(-1, 1);
  AxisBandedQp banded(80);
  banded.settings().max_iter = 2000;
  for (int trial = 0; trial < 100; ++trial) {
    const int T = std::uniform_int_distribution<int>(2, 80)(rng);
    const AxisPlannerProblem p = random_problem(rng, T);
    for (int j = 0; j <= 80; ++j) {  // a random, mostly inconsistent and dependent working set
      for (AxisRow r : {AxisRow::position, AxisRow::velocity, AxisRow::acceleration}) {
        banded.set_working(r, j, side(rng));
      }
    }
    ASSERT_EQ(banded.solve(p), Status::optimal) << "trial " << trial;
    expect_same_optimum(p, banded.v(), banded.info().objective, "random warm", trial);
    // Solved again from its own optimum: no change of the working set.
    ASSERT_EQ(banded.solve(p), Status::optimal);
    EXPECT_EQ(banded.info().iterations, 1);
  }
}

TEST(qpAxisBanded, InfeasibleAndOutOfScopeAreLeftToTheDensePath) {
  AxisPlannerProblem p;
  p.T = 10;
  p.rho = 1e-3;
  p.v_max = 1.0;
  p.a_max = 6.0;
  p.x_target = 1.0;  // 1 m in 0.1 s at |v| <= 1 m/s: unreachable
  AxisBandedQp banded(50);
  EXPECT_NE(banded.solve(p), Status::optimal);
  AxisPlannerQp planner(50);
  EXPECT_EQ(planner.solve(p), Status::infeasible);
  EXPECT_EQ(planner.last_path(), AxisPlannerPath::dense);
  p.x_target = 0.02;  // reachable in 10 samples (at most 0.033 m from rest)
  p.T = 1;  // out of scope (no free variable): dense
  EXPECT_EQ(banded.solve(p), Status::not_solved);
  p.T = 10;
  p.x_max = 0.01;  // target outside the box: dense decides (infeasible)
  EXPECT_EQ(banded.solve(p), Status::not_solved);
  EXPECT_EQ(planner.solve(p), Status::infeasible);
  p.x_max = 1.0;
  ASSERT_EQ(planner.solve(p), Status::optimal);
  EXPECT_EQ(planner.last_path(), AxisPlannerPath::structured);
  expect_same_optimum(p, planner.v(), planner.cost(), "feasible again", 0);
}

// Receding-horizon re-plans of the planner (the structured path with its fallback) against a
// cold dense solve of every axis problem it solved.
struct Throw {
  Eigen::Vector3d p0, v0;
  double tc() const {
    const double dz = p0.z() - (0.35 + 0.031);
    return (v0.z() + std::sqrt(v0.z() * v0.z() + 2 * 9.81 * dz)) / 9.81;
  }
};

void replans_equal_dense(const Throw& f, int& structured, int& solved) {
  using namespace imacatch::planning;
  const PlannerConfig cfg;
  VelocityMatchingPlanner vm(cfg);
  ReferenceInterpolator interp(cfg.T_max, cfg.limits.a_max);
  ReferenceState s0;
  s0.x << 0.45, 0.0, 0.47, 0.0, 0.0, 0.0;
  interp.reset(s0);
  const double tc = f.tc();
  for (int k = 0; k * cfg.dt_p < tc; ++k) {
    const double t = k * cfg.dt_p;
    const double tcv = tc + 0.003 * std::exp(-t / 0.05);  // converging estimate
    Eigen::Vector3d pc = f.p0 + f.v0 * tcv + Eigen::Vector3d(0, 0, -0.5 * 9.81 * tcv * tcv);
    pc.z() = 0.35;
    const CatchTarget c{tcv, pc, f.v0 + Eigen::Vector3d(0, 0, -9.81 * tcv)};
    const ReferenceState now = interp.sample(t);
    const PlanStatus st = vm.plan(now, c);
    if (st == PlanStatus::frozen) continue;
    ASSERT_TRUE(st != PlanStatus::hold && st != PlanStatus::infeasible) << "tick " << k;
    interp.load(vm.current_plan());
    for (int a = 0; a < 6; ++a) {
      const AxisPlannerProblem& p = vm.problem(a);
      const AxisPlannerQp& q = vm.axis_qp(a);
      if (p.x0 == p.x_target && p.v_prev == 0.0 && p.v_target == 0.0) continue;  // skipped
      ++solved;
      // Either fast path (no dense fallback); the closed form takes the axes with at most the
      // terminal velocity row active.
      if (q.last_path() == AxisPlannerPath::structured || q.last_path() == AxisPlannerPath::closed_form) ++structured;
      AxisPlannerQp dense(cfg.T_max);
      dense.set_structured(false);
      ASSERT_EQ(dense.solve(p), Status::optimal) << "tick " << k << " axis " << a;
      const Eigen::VectorXd v = vm.current_plan().v.row(a).head(p.T).transpose();
      EXPECT_LT((v - Eigen::VectorXd(dense.v())).lpNorm<Eigen::Infinity>(), 1e-8)
          << "tick " << k << " axis " << a << " T " << p.T;
      EXPECT_NEAR(q.cost(), dense.cost(), 1e-10 * std::max(1.0, dense.cost()));
    }
  }
}

TEST(qpAxisBanded, HardThrowReplansEqualTheDenseSolver) {
  // The benchmark's 2-D throw: apex 0.88 m, 1.07 m travel in y, T_p from 62 down.
  int structured = 0, solved = 0;
  replans_equal_dense({Eigen::Vector3d(0.45, -1.5, 0.45), Eigen::Vector3d(0.0, 1.74, 2.9)},
                      structured, solved);
  EXPECT_GT(solved, 100);
  EXPECT_EQ(structured, solved);  // no fallback on this flight
}

TEST(qpAxisBanded, RandomisedPaperThrowsReplanEqualTheDenseSolver) {
  // Throws in the y-z plane like the paper's: apex 0.84-0.98 m, 1.02-1.12 m travel in y.
  std::mt19937 rng(53);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int structured = 0, solved = 0;
  for (int n = 0; n < 8; ++n) {
    const double z0 = 0.25 + 0.2 * U(rng), apex = 0.84 + 0.14 * U(rng);
    const double travel = 1.02 + 0.10 * U(rng);
    Throw f{Eigen::Vector3d(0.45, -1.7 + 0.2 * U(rng), z0),
            Eigen::Vector3d(0.0, 0.0, std::sqrt(2 * 9.81 * (apex - z0)))};
    f.v0.y() = travel / f.tc();
    replans_equal_dense(f, structured, solved);
  }
  EXPECT_GT(structured, 0.95 * solved);
}

TEST(qpAxisBanded, ThrowerFirstPlansNeedNoDenseFallback) {
  // First plans of throws from 1.5-2.5 m (bench_planning's Thrower3DFacing generator, another
  // seed), basket facing: large lateral moves whose optimum accelerates at a_max at both ends,
  // some against the position box. The planner takes most axes by the clipped closed form now;
  // every axis is also solved here by the structured solver alone from a cold (empty) working
  // set, the sweeps' case. Before the sweeps, Goldfarb-Idnani needed 24-34 single-row changes and
  // 2 of 64 such plans exceeded its budget (dense fallback).
  using namespace imacatch::planning;
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const PlannerConfig cfg;
  ReferenceState s0;
  s0.x << 0.45, 0.0, 0.47, 0.0, 0.0, 0.0;
  int iterated = 0;
  for (int n = 0; n < 64; ++n) {
    const Eigen::Vector3d aim(0.45 + 0.4 * (U(rng) - 0.5), 0.4 * (U(rng) - 0.5), 0.35 + 0.031);
    const double d = 1.5 + U(rng), az = (U(rng) - 0.5) * 1.0472, tf = 0.45 + 0.35 * U(rng);
    const Eigen::Vector3d p0 = aim + Eigen::Vector3d(d * std::sin(az), -d * std::cos(az), 0.0) +
                               Eigen::Vector3d(0, 0, 0.9 + 0.2 * U(rng) - aim.z());
    const Eigen::Vector3d v0 = (aim - p0) / tf + Eigen::Vector3d(0, 0, 0.5 * 9.81 * tf);
    estimation::CatchPrediction pred;
    pred.t_c = tf;
    pred.ball_position = aim;
    pred.position = aim - Eigen::Vector3d(0, 0, 0.031);
    pred.velocity = v0 + Eigen::Vector3d(0, 0, -9.81 * tf);
    VelocityMatchingPlanner vm(cfg);
    const PlanStatus st = vm.plan(s0, to_facing_catch_target(pred, 0.7854, 0.031));
    ASSERT_TRUE(st == PlanStatus::catch_plan || st == PlanStatus::nearest_feasible) << "throw " << n;
    for (int a = 0; a < 6; ++a) {
      const AxisPlannerProblem& p = vm.problem(a);
      if (vm.outcome(a).clamped) continue;  // re-solved from its own guess
      const AxisPlannerQp& q = vm.axis_qp(a);
      if (p.x0 == p.x_target && p.v_prev == 0.0 && p.v_target == 0.0) continue;  // skipped
      EXPECT_NE(q.last_path(), AxisPlannerPath::dense) << "throw " << n << " axis " << a;
      AxisPlannerQp cold(cfg.T_max);
      ASSERT_EQ(cold.solve(p, /*closed_form=*/false), Status::optimal) << "throw " << n << " axis " << a;
      EXPECT_EQ(cold.last_path(), AxisPlannerPath::structured) << "throw " << n << " axis " << a;
      if (cold.info().iterations > 2) ++iterated;
      AxisPlannerQp dense(cfg.T_max);
      dense.set_structured(false);
      ASSERT_EQ(dense.solve(p), Status::optimal) << "throw " << n << " axis " << a;
      const Eigen::VectorXd v = vm.current_plan().v.row(a).head(p.T).transpose();
      EXPECT_LT((v - Eigen::VectorXd(dense.v())).lpNorm<Eigen::Infinity>(), 1e-8)
          << "throw " << n << " axis " << a;
      EXPECT_LT((Eigen::VectorXd(cold.v()) - Eigen::VectorXd(dense.v())).lpNorm<Eigen::Infinity>(), 1e-8)
          << "throw " << n << " axis " << a;
    }
  }
  EXPECT_GT(iterated, 32);  // the structured solver's sweeps and iterations did work on many axes
}

}  // namespace
}  // namespace imacatch::qp
