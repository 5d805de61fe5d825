// FaceRefinement (qp/face_refinement.hpp): the long-double crossover of the interior point
// (issue 21). Truths: vertices by hand, the intersection of two rows parallel to 1e-7 by Cramer's
// rule in 113-bit __float128, and the generator's constructed optima.
#include "imacatch/qp/face_refinement.hpp"
#include "imacatch/qp/interior_point.hpp"
#include "imacatch/qp/kkt_check.hpp"
#include "qp_generators.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace imacatch::qp {
namespace {

using test::HardClass;
using test::Problem;

constexpr double kNoBound = 1e30;

struct Lp {
  Eigen::MatrixXd H, A;
  Eigen::VectorXd g, lb, ub, bl, bu;
  QpView view() const { return QpView{H, g, lb, ub, A, bl, bu}; }
};

Lp box_problem(int n, int m, double lo, double hi) {
  Lp p;
  p.H = Eigen::MatrixXd::Zero(n, n);
  p.A = Eigen::MatrixXd::Zero(m, n);
  p.g = Eigen::VectorXd::Zero(n);
  p.lb = Eigen::VectorXd::Constant(n, lo);
  p.ub = Eigen::VectorXd::Constant(n, hi);
  p.bl = Eigen::VectorXd::Constant(m, -kNoBound);
  p.bu = Eigen::VectorXd::Constant(m, kNoBound);
  return p;
}

// Two rows parallel to 1e-7 meet at a vertex that double precision resolves only to ~1e-9:
// a1 = (0.7, 1.3), a2 = a1 + d (0.9, -0.4) with d = 1.1e-7, both active upper sides, b from
// x* = (0.3, 0.7) rounded to double. The truth is the intersection of the stored data, by Cramer's rule in
// __float128 (113 bits).
TEST(qpFaceRefinement, NearParallelVertexIsResolvedInLongDouble) {
  Lp p = box_problem(2, 2, -10.0, 10.0);
  const double d = 1.1e-7;
  p.A << 0.7, 1.3, 0.7 + 0.9 * d, 1.3 - 0.4 * d;
  p.bu << p.A.row(0).dot(Eigen::Vector2d(0.3, 0.7)), p.A.row(1).dot(Eigen::Vector2d(0.3, 0.7));
  p.g = -(p.A.row(0) + p.A.row(1)).transpose();  // multipliers 1, 1: the vertex is the optimum
  using Q = __float128;
  const Q a11 = p.A(0, 0), a12 = p.A(0, 1), a21 = p.A(1, 0), a22 = p.A(1, 1);
  const Q b1 = p.bu(0), b2 = p.bu(1);
  const Q det = a11 * a22 - a12 * a21;
  const double x1 = static_cast<double>((b1 * a22 - a12 * b2) / det);
  const double x2 = static_cast<double>((a11 * b2 - b1 * a21) / det);
  // Double precision: the same 2x2 solve by LU in double is off by ~1e-9.
  const Eigen::Vector2d x_double = p.A.partialPivLu().solve(p.bu);
  const double double_error = std::max(std::abs(x_double(0) - x1), std::abs(x_double(1) - x2));

  FaceRefinement face(2, 2);
  Eigen::VectorXd x(2);
  x << 0.3 + 4e-9, 0.7 - 3e-9;
  const int k[] = {2, 3};
  const int side[] = {-1, -1};
  ASSERT_EQ(face.refine(p.view(), x, k, side, 2), FaceRefinement::Result::minimiser);
  EXPECT_EQ(face.basis_size(), 2);
  const double error = std::max(std::abs(x(0) - x1), std::abs(x(1) - x2));
  EXPECT_LT(error, 1e-12) << "double LU was off by " << double_error;
  EXPECT_GT(double_error, 100.0 * error);  // what the long double buys here (measured ~1e-9)
}

// max x1 + x2 over {0 <= x1 <= 1.5, 0 <= x2 <= 3, x1 + 2 x2 <= 4}: optimal vertex (1.5, 1.25)
// (the other vertices, (0, 2), (0, 0), (1.5, 0), have a smaller objective).
Lp vertex_lp() {
  Lp p = box_problem(2, 1, 0.0, 3.0);
  p.ub(0) = 1.5;
  p.A << 1.0, 2.0;
  p.bu << 4.0;
  p.g << -1.0, -1.0;
  return p;
}

// An LP from an interior point with nothing held: the projected steepest-descent rays are blocked
// by x1 <= 1.5, then by x1 + 2 x2 <= 4; the result is the optimal vertex (1.5, 1.25).
TEST(qpFaceRefinement, BlockingSidesAreHeldOnTheWayToTheVertex) {
  const Lp p = vertex_lp();
  FaceRefinement face(2, 1);
  Eigen::VectorXd x(2);
  x << 0.5, 0.5;
  ASSERT_EQ(face.refine(p.view(), x, nullptr, nullptr, 0), FaceRefinement::Result::minimiser);
  EXPECT_NEAR(x(0), 1.5, 1e-15);
  EXPECT_NEAR(x(1), 1.25, 1e-15);
  EXPECT_EQ(face.steps(), 2);
  EXPECT_EQ(face.basis_size(), 2);
}

// A wrong face: from the vertex (0, 2) of the same LP, holding x1 >= 0 and x1 + 2 x2 <= 4, the
// minimiser on that face is the vertex itself, and the least squares cannot fit the gradient
// with non-negative multipliers (x1 >= 0 would need -1/2). release() keeps only the row (the
// side with a positive multiplier) and walks along it to the optimum (1.5, 1.25), where the
// residual vanishes.
TEST(qpFaceRefinement, ReleaseLeavesAWrongFace) {
  const Lp p = vertex_lp();
  FaceRefinement face(2, 1);
  Eigen::VectorXd x(2);
  x << 0.0, 2.0;
  const int k[] = {0, 2};
  const int side[] = {1, -1};
  ASSERT_EQ(face.refine(p.view(), x, k, side, 2), FaceRefinement::Result::minimiser);
  EXPECT_NEAR(x(0), 0.0, 1e-15);
  EXPECT_NEAR(x(1), 2.0, 1e-15);
  Eigen::VectorXd v(3);
  face.multipliers(p.view(), 1e-9, v);
  EXPECT_GT(face.residual(), 0.1);
  ASSERT_EQ(face.release(p.view(), x), FaceRefinement::Result::minimiser);
  EXPECT_NEAR(x(0), 1.5, 1e-15);
  EXPECT_NEAR(x(1), 1.25, 1e-15);
  face.multipliers(p.view(), 1e-9, v);
  EXPECT_LT(face.residual(), 1e-15);
  // OSQP's y = -v: x1 <= 1.5 carries 1/2, the row 1/2 (H x + g + y_b + Aᵀ y_r = 0).
  EXPECT_NEAR(-v(0), 0.5, 1e-14);
  EXPECT_NEAR(-v(2), 0.5, 1e-14);
}

// A quadratic on a held equality face whose minimiser (13/3, -2/3, -2/3) leaves the bounds
// x >= 0: x2 and x3 block and are held; min 1/2 |x|^2 - 5 x1 s.t. x1 + x2 + x3 = 3, x >= 0 has
// x* = (3, 0, 0) (KKT: x1 - 5 + lambda = 0 with lambda = 2, x2 + lambda - mu2 = 0, mu2 = 2 >= 0).
TEST(qpFaceRefinement, CurvedFaceMinimiserStopsAtTheBounds) {
  Lp p = box_problem(3, 1, 0.0, 10.0);
  p.H.setIdentity();
  p.g << -5.0, 0.0, 0.0;
  p.A << 1.0, 1.0, 1.0;
  p.bl << 3.0;
  p.bu << 3.0;
  FaceRefinement face(3, 1);
  Eigen::VectorXd x(3);
  x << 1.0, 1.0, 1.0;
  const int k[] = {3};
  const int side[] = {0};
  ASSERT_EQ(face.refine(p.view(), x, k, side, 1), FaceRefinement::Result::minimiser);
  EXPECT_NEAR(x(0), 3.0, 1e-14);
  EXPECT_NEAR(x(1), 0.0, 1e-14);
  EXPECT_NEAR(x(2), 0.0, 1e-14);
  Eigen::VectorXd v(4);
  EXPECT_TRUE(face.multipliers(p.view(), 1e-9, v));
  // y = -v in OSQP's convention (H x + g + y_b + Aᵀ y_r = 0): y_row = 2, y_b2 = y_b3 = -2.
  EXPECT_NEAR(-v(3), 2.0, 1e-13);
  EXPECT_NEAR(-v(1), -2.0, 1e-13);
  EXPECT_NEAR(-v(2), -2.0, 1e-13);
  EXPECT_NEAR(v(0), 0.0, 1e-13);
}

// A descent ray on the face that no side blocks: unbounded, x untouched.
TEST(qpFaceRefinement, UnblockedRayIsUnboundedAndLeavesX) {
  Lp p = box_problem(2, 0, 0.0, kNoBound);
  p.g << -1.0, 0.0;
  FaceRefinement face(2, 0);
  Eigen::VectorXd x(2);
  x << 1.0, 2.0;
  const int k[] = {1};
  const int side[] = {1};
  EXPECT_EQ(face.refine(p.view(), x, k, side, 1), FaceRefinement::Result::unbounded);
  EXPECT_EQ(x(0), 1.0);
  EXPECT_EQ(x(1), 2.0);
}

// On generated problems with rows parallel to 1e-7, from the interior point's own x (the
// constraints active there held): the refined x has the constructed objective to 1e-11, and the
// NNLS multipliers (angle-cosine entering rule) pass the certified KKT check. The interior point's
// x and multipliers alone pass it on fewer of them (measured: 2 of 9 here; the refinement 9 of 9).
TEST(qpFaceRefinement, NearParallelOptimaAreCertifiedAfterTheRefinement) {
  int certified = 0, certified_raw = 0, total = 0;
  std::mt19937 rng(3);
  for (int n : {30, 60}) {
    for (int k = 0; k < 3; ++k) {
      const Problem p = test::hard_problem(rng, HardClass::near_parallel, n);
      const QpView view{p.H, p.g, p.lb, p.ub, p.A, p.bl, p.bu};
      InteriorPointQp ipm(n, p.m());
      ipm.solve(view);
      Eigen::VectorXd scratch(2 * n + p.m());
      const KktTolerances tol;
      certified_raw += kkt_certified(
          kkt_residuals(view, ipm.x(), ipm.y_bounds(), ipm.y_rows(), scratch), tol);
      ipm.crossover(view, 1e-7);
      const Eigen::VectorXd x = ipm.x();
      const double f = 0.5 * x.dot(p.H * x) + p.g.dot(x);
      EXPECT_LT(std::abs(f - p.f_star) / std::max(1.0, std::abs(p.f_star)), 1e-11) << "n=" << n << " #" << k;
      const KktResiduals r = kkt_residuals(view, x, ipm.y_bounds(), ipm.y_rows(), scratch);
      certified += kkt_certified(r, tol);
      ++total;
    }
  }
  EXPECT_EQ(certified, total);
  EXPECT_LT(certified_raw, total);
}

}  // namespace
}  // namespace imacatch::qp
