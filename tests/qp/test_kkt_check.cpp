// The certified verdicts of kkt_check.hpp (issue 21): points that are stationary but carry a
// multiplier of the wrong sign or a positive duality gap are rejected, true optima and true
// Farkas certificates pass. Truths: closed-form optima of box LPs and small QPs (weak duality:
// the reported gap bounds f(x) - f*), and the solver's own verdicts checked against them.
#include "imacatch/qp/dense_qp.hpp"
#include "imacatch/qp/kkt_check.hpp"
#include "qp_test_utils.hpp"

#include <gtest/gtest.h>

#include <random>

namespace imacatch::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Data {
  Eigen::MatrixXd H, A;
  Eigen::VectorXd g, lb, ub, bl, bu;
  QpView view() const { return {H, g, lb, ub, A, bl, bu}; }
};

KktResiduals check(const Data& d, const Eigen::VectorXd& x, const Eigen::VectorXd& yb,
                   const Eigen::VectorXd& yr) {
  Eigen::VectorXd scratch(2 * d.H.rows() + d.A.rows());
  return kkt_residuals(d.view(), x, yb, yr, scratch);
}

// min 1/2 x^2 - x, x >= 0: optimum x = 1, y = 0. The point x = 0 with y = +1 (an "upper-side"
// multiplier on a bound that does not exist) is stationary but not optimal.
TEST(qpKktCheck, WrongSignMultiplierOnAMissingSideIsRejected) {
  Data d{Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(0, 1), -Eigen::VectorXd::Ones(1),
         Eigen::VectorXd::Zero(1),    Eigen::VectorXd::Constant(1, kInf), Eigen::VectorXd(0),
         Eigen::VectorXd(0)};
  const Eigen::VectorXd none(0);
  const KktResiduals fake = check(d, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1), none);
  EXPECT_EQ(fake.dual, 0.0);     // stationary: 0 - 1 + 1
  EXPECT_EQ(fake.primal, 0.0);   // feasible
  EXPECT_DOUBLE_EQ(fake.dual_sign, 1.0);  // |y| / max(1, |g|, |y|)
  EXPECT_FALSE(kkt_certified(fake, KktTolerances{}));
  const KktResiduals truth = check(d, Eigen::VectorXd::Ones(1), Eigen::VectorXd::Zero(1), none);
  EXPECT_TRUE(kkt_certified(truth, KktTolerances{}));
  EXPECT_DOUBLE_EQ(truth.objective, -0.5);
}

// min -1e-9 x2, 0 <= x <= 1e3: f* = -1e-6 at x2 = 1e3. The point x = 0 with y = 0 leaves a
// stationarity residual of 1e-9 (relative: passes the dual test) and f - d = 0, yet it is 1e-6
// off f*: weak duality needs a stationary y. The residual times the distance to the farther
// bound (1e-9 * 1e3) now enters the gap, so it is rejected, while the optimum still passes.
TEST(qpKktCheck, StationarityResidualTimesTheBoxEntersTheGap) {
  Data d{Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(0, 2), Eigen::VectorXd(2),
         Eigen::VectorXd::Zero(2),    Eigen::VectorXd::Constant(2, 1e3), Eigen::VectorXd(0),
         Eigen::VectorXd(0)};
  d.g << 0.0, -1e-9;
  const Eigen::VectorXd none(0);
  const KktResiduals fake = check(d, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2), none);
  EXPECT_NEAR(fake.dual, 1e-9, 1e-15);
  EXPECT_EQ(fake.primal, 0.0);
  EXPECT_NEAR(fake.gap, 1e-6, 1e-12);  // f - d = 0; the residual term 1e-9 * 1e3
  EXPECT_FALSE(kkt_certified(fake, KktTolerances{}));
  Eigen::VectorXd x(2), yb(2);
  x << 0.0, 1e3;
  yb << 0.0, 1e-9;  // upper side of x2 active
  const KktResiduals truth = check(d, x, yb, none);
  EXPECT_TRUE(kkt_certified(truth, KktTolerances{}));
  EXPECT_NEAR(truth.objective, -1e-6, 1e-18);
}

// Box LP min cᵀx, 0 <= x <= 1 (closed form f* = sum min(c_j, 0)): at any vertex v, y = -c is
// stationary; at a wrong vertex the multipliers sit on inactive sides, the gap is positive and
// bounds f(v) - f* (weak duality), at the right vertex the gap is zero.
TEST(qpKktCheck, StationaryWrongVertexHasPositiveGapBoundingTheError) {
  std::mt19937 rng(31);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 3 + trial % 7;
    Data d{Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(0, n), Eigen::VectorXd(n),
           Eigen::VectorXd::Zero(n),    Eigen::VectorXd::Ones(n),    Eigen::VectorXd(0),
           Eigen::VectorXd(0)};
    for (int j = 0; j < n; ++j) d.g(j) = N(rng);
    Eigen::VectorXd best(n), wrong(n);
    double f_star = 0.0;
    for (int j = 0; j < n; ++j) {
      best(j) = d.g(j) < 0.0 ? 1.0 : 0.0;
      f_star += std::min(d.g(j), 0.0);
      wrong(j) = best(j);
    }
    wrong(trial % n) = 1.0 - wrong(trial % n);  // one coordinate at the other end
    const Eigen::VectorXd y = -d.g;
    const Eigen::VectorXd none(0);
    const KktResiduals bad = check(d, wrong, y, none);
    EXPECT_EQ(bad.dual, 0.0) << trial;
    EXPECT_EQ(bad.primal, 0.0) << trial;
    EXPECT_EQ(bad.dual_sign, 0.0) << trial;  // every side has a bound
    const double f_wrong = d.g.dot(wrong);
    const double scale = std::max({1.0, std::abs(f_wrong), std::abs(d.g.dot(best))});
    EXPECT_GE(bad.gap * scale, (f_wrong - f_star) * (1.0 - 1e-12)) << trial;
    EXPECT_NEAR(bad.gap * scale, std::abs(d.g(trial % n)), 1e-12 * scale) << trial;
    EXPECT_FALSE(kkt_certified(bad, KktTolerances{})) << trial;
    const KktResiduals good = check(d, best, y, none);
    EXPECT_LE(good.gap, 1e-15) << trial;
    EXPECT_TRUE(kkt_certified(good, KktTolerances{})) << trial;
  }
}

// A row multiplier of the wrong sign on a two-sided row: x1 + x2 in [1, 4], min 1/2 |x|^2.
// Optimum x = (1/2, 1/2) with y_row = -1/2 (lower side). The point x = (2, 2) with
// y_row = -2 is stationary but its lower side is inactive: gap 2 * (4 - 1) / scale.
TEST(qpKktCheck, MultiplierOnAnInactiveRowSideIsRejected) {
  Data d{Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Ones(1, 2), Eigen::VectorXd::Zero(2),
         Eigen::VectorXd::Constant(2, -kInf), Eigen::VectorXd::Constant(2, kInf),
         Eigen::VectorXd::Constant(1, 1.0), Eigen::VectorXd::Constant(1, 4.0)};
  const Eigen::VectorXd yb = Eigen::VectorXd::Zero(2);
  const KktResiduals fake =
      check(d, Eigen::Vector2d(2.0, 2.0), yb, Eigen::VectorXd::Constant(1, -2.0));
  EXPECT_EQ(fake.dual, 0.0);
  EXPECT_EQ(fake.primal, 0.0);
  // f = 4, d = -4 - (-2 * 1) = -2: gap 6 / max(1, 4, 2).
  EXPECT_DOUBLE_EQ(fake.gap, 1.5);
  EXPECT_FALSE(kkt_certified(fake, KktTolerances{}));
  const KktResiduals truth =
      check(d, Eigen::Vector2d(0.5, 0.5), yb, Eigen::VectorXd::Constant(1, -0.5));
  EXPECT_TRUE(kkt_certified(truth, KktTolerances{}));
}

// x1 + x2 >= 3 with 0 <= x <= 1 admits no point: y_row = -1 (lower), y_b = (1, 1) (upper)
// gives y_b + Aᵀ y_r = 0 and sigma(y) = -3 + 2 < 0. Certificates that miss either part fail.
TEST(qpKktCheck, FarkasCertificateIsCheckedOnTheData) {
  Data d{Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Ones(1, 2), Eigen::VectorXd::Zero(2),
         Eigen::VectorXd::Zero(2),    Eigen::VectorXd::Ones(2),    Eigen::VectorXd::Constant(1, 3.0),
         Eigen::VectorXd::Constant(1, kInf)};
  Eigen::VectorXd scratch(5);
  const Eigen::VectorXd yr = Eigen::VectorXd::Constant(1, -1.0);
  const FarkasResiduals good = farkas_residuals(d.view(), Eigen::Vector2d(1.0, 1.0), yr, scratch);
  EXPECT_EQ(good.w1, 0.0);
  EXPECT_DOUBLE_EQ(good.support, -1.0);
  EXPECT_TRUE(farkas_certified(good, 1.0, 1e-6));
  // A'y != 0.
  const FarkasResiduals tilted = farkas_residuals(d.view(), Eigen::Vector2d(1.0, 0.0), yr, scratch);
  EXPECT_DOUBLE_EQ(tilted.w1, 1.0);
  EXPECT_FALSE(farkas_certified(tilted, 1.0, 1e-6));
  // The row's upper side has no bound: sigma = +inf.
  const FarkasResiduals wrong_side = farkas_residuals(
      d.view(), Eigen::Vector2d(-1.0, -1.0), Eigen::VectorXd::Constant(1, 1.0), scratch);
  EXPECT_FALSE(farkas_certified(wrong_side, 1.0, 1e-6));
  // With x <= 2 the same y has sigma = -3 + 4 > 0: feasible, not certified.
  d.ub.setConstant(2.0);
  const FarkasResiduals feasible = farkas_residuals(d.view(), Eigen::Vector2d(1.0, 1.0), yr, scratch);
  EXPECT_DOUBLE_EQ(feasible.support, 1.0);
  EXPECT_FALSE(farkas_certified(feasible, 1.0, 1e-6));
  // The solver agrees on both.
  DenseQp qp(2, 1);
  d.ub.setOnes();
  EXPECT_EQ(qp.solve(d.view(), true), Status::infeasible);
  d.ub.setConstant(2.0);
  EXPECT_EQ(qp.solve(d.view(), true), Status::optimal);
}

// The solver's reported gap and sign residual are those of its returned (x, y) on the data
// (recomputed here by the test's own KKT measure: complementarity products, signs).
TEST(qpKktCheck, SolverVerdictCarriesTheCertifiedResiduals) {
  std::mt19937 rng(32);
  for (int trial = 0; trial < 20; ++trial) {
    test::GenOptions o;
    o.n = 5 + trial;
    o.m = 2 * o.n;
    o.rank = trial % 3 == 0 ? o.n / 2 : -1;
    const test::Problem p = test::random_problem(rng, o);
    DenseQp qp;
    qp.settings().verify_always = true;
    test::load(qp, p);
    ASSERT_EQ(qp.solve(), Status::optimal) << trial;
    const Info& info = qp.info();
    EXPECT_GE(info.duality_gap, 0.0) << trial;
    EXPECT_LE(info.duality_gap, qp.settings().gap_tol) << trial;
    EXPECT_LE(info.dual_sign_residual, qp.settings().verify_tol) << trial;
    const auto e = test::kkt_error(p, qp.x(), qp.y_bounds(), qp.y_rows());
    EXPECT_LT(e.complementarity, 1e-6) << trial;
    EXPECT_LT(e.dual, 1e-6) << trial;
    const double f = p.H.rows() > 0 ? test::objective(p, qp.x()) : 0.0;
    EXPECT_NEAR(f, test::objective(p, p.x_star), 1e-8 * std::max(1.0, std::abs(f))) << trial;
  }
}

}  // namespace
}  // namespace imacatch::qp

namespace imacatch::qp {
namespace {

// max x1 s.t. x1 + x2 <= B, x1 + (1 + eps) x2 >= B: x* = (B, 0), y = (1 + 1/eps, -1/eps). With
// nearly parallel rows (eps = 1e-9) the support function sums terms of 1e12 whose double products
// may each be off by u |y_k b_k|: the certificate must not claim a 1e-8 gap it cannot resolve
// (the reported gap carries u sum |y_k b_k|), while the same LP with eps = 0.5 certifies.
Data parallel_rows_lp(double eps, double B) {
  Data d{Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd(2, 2), Eigen::Vector2d(-1.0, 0.0),
         Eigen::VectorXd::Constant(2, -kInf), Eigen::VectorXd::Constant(2, kInf), Eigen::Vector2d(-kInf, B),
         Eigen::Vector2d(B, kInf)};
  d.A << 1.0, 1.0, 1.0, 1.0 + eps;
  return d;
}

TEST(qpKktCheck, HugeMultipliersCannotCertifyBelowTheirRoundOff) {
  const double B = 1e3;
  for (const double eps : {0.5, 1e-9}) {
    const Data d = parallel_rows_lp(eps, B);
    const Eigen::Vector2d x(B, 0.0), yr(1.0 + 1.0 / eps, -1.0 / eps);
    const KktResiduals r = check(d, x, Eigen::Vector2d::Zero(), yr);
    EXPECT_LE(r.primal, 1e-15) << eps;
    EXPECT_LE(r.dual, KktTolerances{}.dual) << eps;  // stationary to the tolerance (1.2e-7 at 1e-9: rounding of 1 + eps)
    EXPECT_DOUBLE_EQ(r.objective, -B);
    const double u = std::numeric_limits<double>::epsilon() / 2;
    const double floor = u * (std::abs(yr(0) * B) + std::abs(yr(1) * B)) / B;  // / max(1, |f|, |d|)
    EXPECT_GE(r.gap, floor * (1.0 - 1e-12)) << eps;
    EXPECT_EQ(kkt_certified(r, KktTolerances{}), eps == 0.5) << "eps " << eps << " gap " << r.gap;
  }
}

// An infeasible x with a multiplier on the violated side: the gap carries |y| * violation (how
// far below f* such an x may lie), here on a 1-D bound with a large multiplier.
TEST(qpKktCheck, ViolationTimesMultiplierIsCounted) {
  // min -x s.t. x <= 1 (bound): x* = 1, y = 1. Scale the objective by 1e6: y = 1e6.
  Data d{Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Zero(0, 1), Eigen::VectorXd::Constant(1, -1e6),
         Eigen::VectorXd::Constant(1, -kInf), Eigen::VectorXd::Ones(1), Eigen::VectorXd(0), Eigen::VectorXd(0)};
  const double delta = 1e-12;  // primal violation far inside tol.primal
  const KktResiduals r = check(d, Eigen::VectorXd::Constant(1, 1.0 + delta), Eigen::VectorXd::Constant(1, 1e6), Eigen::VectorXd(0));
  EXPECT_LE(r.primal, 1e-11);
  // |f - d| = 1e6 delta (the complementarity product) plus 1e6 delta (the violation term).
  EXPECT_NEAR(r.gap * 1e6, 2.0 * 1e6 * delta, 1e-9);
}

}  // namespace
}  // namespace imacatch::qp
