#pragma once
// Exact refinement of an approximate optimum onto a face of the constraint set, in long double
// (issue 21): the primal half of the interior point's crossover.
//
//   minimise 1/2 x'Hx + g'x   s.t.  lb <= x <= ub,   bl <= A x <= bu
//
// Why. Near rows parallel to 1e-7 the interior point stops with x right to 1e-9 - 1e-12 in the
// objective, but not on the face its active constraints define: stationarity at its x then has
// a residual that no multiplier set removes (|H x + g - N u| ~ 1e-10 relative), and the certified
// gap, which weights that residual by the box, fails. Rounding x onto the face in double does
// not help either: the intersection of rows parallel to 1e-7 moves by 1e7 times the round-off.
//
// What. Given held sides S (bound or row sides taken as equalities c_k x = b_k), refine() moves x
// to the minimiser of f on the affine set of S, holding every further side that blocks the way
// (a primal active-set method that only adds):
//   1. Basis. An orthonormal basis Q = [Y Z] of R^n with Y spanning the held normals, from the
//      Householder QR with column pivoting of the held normals, W P = Q [R; 0], rebuilt whenever
//      a side is held. The pivots with |R_jj| above kDependentTol |R_00| are the basis sides; the
//      others are held but dependent (rows parallel to 1e-7 keep a part of 1e-7 and are
//      independent). Pivoting matters: grown one normal at a time without it, rows within
//      1e-10 - 1e-14 of the span of earlier ones (pairs of near-parallel pairs) entered the
//      basis, and holding them exactly moved x by the inverse of that part (measured: 3e3 on
//      an n = 30 near_parallel problem). A side that blocks on the way joins by one more
//      reflector (O(n^2)) when its part outside Y exceeds kAppendTol |c|, else by a rebuild.
//   2. Projection. x <- x + Y z with Rᵀ z = b_S - C_S x (forward substitution), two passes: x on
//      the affine set of the basis sides.
//   3. Direction on the face. Reduced Hessian K = Zᵀ H Z = (Fᵀ Z)ᵀ (Fᵀ Z), H = F Fᵀ from one
//      pivoted Cholesky of H per refine (curvature below kRankTol of the largest dropped), by
//      pivoted Cholesky (curvature below
//      kRankTol of its largest diagonal counts as none); the minimiser on the resolved directions,
//      dx = Z w; if the gradient left on the unresolved directions exceeds kSlopeTol of the
//      gradient's size, the zero-curvature descent ray instead (as DenseQp's feasible polish).
//      H = 0 (an LP): the ray is the projected steepest descent -Z Zᵀ (H x + g).
//   4. Ratio test over the sides not held (long double), step, the blocking side is held; stop
//      at the minimiser (a full step) or when no direction is left.
//   5. Multipliers (multipliers()): the sides active at the refined x are the columns n_k (inward
//      normals; an equality gives +c and -c), and
//        min | N u - (H x + g) |_2   s.t.  u >= 0
//      is solved by Lawson & Hanson's NNLS (Solving Least Squares Problems, 1974, ch. 23): the
//      passive set grows by one column, a least-squares solution with a non-positive entry
//      moves back to the boundary and those columns leave. Least squares on the passive set by
//      Householder QR, appended column by column; every candidate's normal is kept in the QR's
//      coordinates (T = Qᵀ N, one reflector per append, O(n) per candidate), so the entering
//      test costs O(n) per candidate; a removal restores the triangle by Givens rotations on T; a column whose part
//      outside the passive span is below kDependentTol times the largest normal is dependent
//      and blocked, and so is one whose least-squares coefficient comes out non-positive on
//      entering (Lawson & Hanson's safeguard against a part too small to resolve). The entering column is the one whose part p_k outside the passive span makes
//      the largest angle cosine p_kᵀ res / (|p_k| |res|) with the residual (above
//      kNnlsCosineTol), not Lawson & Hanson's largest n_kᵀ res: with columns parallel to 1e-7
//      the residual can stay at 1e-10 relative while every n_kᵀ res is at the round-off level,
//      because |p_k| ~ 1e-7 |n_k| (measured on near_parallel: the plain rule, in double and in
//      long double, left 1e-10 - 1e-9 relative residuals on optima whose constructed
//      multipliers fit to 1e-14). The multipliers it finds are a vertex of the multiplier
//      polytope and can be large (1e5 - 1e8 with rows parallel to 1e-7); the certified check
//      that follows counts their round-off.
//   6. Release (release()): when the least squares leaves a residual, only the equalities and
//      the sides with a positive multiplier stay held, and steps 1-4 walk on from x.
// Every quantity (C x, the basis, K, the least squares) is formed in long double from the double data, so the face
// of rows parallel to 1e-7 is resolved to about 1e7 * 2^-64 ~ 1e-12.
//
// Cost O(n^2 h) per held side for the basis (h: held sides), O(n m) per ratio test, O(n^2 (n - r) + (n - r)^3) per
// direction when H != 0 (r: basis size); at most 2 (n + m) + 10 steps and kRebuildBudget pivoted
// rebuilds within a walk over refine() and every release() after it (then step_limit). Real-time shape: resize(n, m)
// allocates everything; refine() neither allocates, throws nor logs.
#include "imacatch/qp/qp_view.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace imacatch::qp {

class FaceRefinement {
public:
  enum class Result : std::int8_t {
    minimiser,   // x is the minimiser of f on the final face (every other side holds)
    unbounded,   // a descent ray on the face that no side blocks (x unchanged)
    step_limit,  // more than 2 (n + m) + 10 steps (x unchanged)
  };

  FaceRefinement() = default;
  FaceRefinement(int n, int m) { resize(n, m); }
  void resize(int n, int m);

  // Refines x (size n) for problem p, holding sides (k[i], side[i]), i < count: k < n is bound k,
  // else row k - n; side +1 the lower side, -1 the upper side, 0 an equality (lower = upper).
  Result refine(const QpView& p, Eigen::Ref<Eigen::VectorXd> x, const int* k, const int* side,
                int count) noexcept;
  // Multipliers of the refined x (after refine() returned minimiser), in the interior point's
  // convention v_k = (lower side's) - (upper side's), i.e. y = -v in OSQP's: non-negative least
  // squares on the sides active at x (slack below slack_tol per unit row norm, relative to
  // max(1, |b| / |a|)), see step 5. v has n + m entries (bounds, then rows). True if the least
  // squares converged (residual below kNnlsResidualTol, or no column left to enter).
  bool multipliers(const QpView& p, double slack_tol, Eigen::Ref<Eigen::VectorXd> v) noexcept;
  // After multipliers(): when the least squares leaves a residual (x is not optimal), holds only
  // the equalities and the sides with a positive multiplier and walks to the minimiser on that
  // larger face (steps 1-4 from x). The residual r of the least squares is then a feasible
  // descent direction on it (N_Pᵀ r = 0 on the passive sides, n_kᵀ r <= 0 on the others), so f
  // decreases: a primal active-set step that releases every side the multipliers do not need.
  Result release(const QpView& p, Eigen::Ref<Eigen::VectorXd> x) noexcept;
  double residual() const { return static_cast<double>(residual_); }  // |res| / max(1, |H x + g|)
  int steps() const { return steps_; }          // sides held on the way (after refine)
  int basis_size() const { return rank_; }      // independent held normals

private:
  using Real = long double;
  using RMatrix = Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>;
  using RVector = Eigen::Matrix<Real, Eigen::Dynamic, 1>;
  static constexpr Real kDependentTol = 1e-14L;  // part outside the basis / largest normal
  static constexpr int kStepBudgetPerSide = 2;   // steps: 2 (n + m) + 10 over refine + releases
  static constexpr int kRebuildBudget = 12;      // pivoted rebuilds (O(n^2 h) each) per refine
  static constexpr Real kAppendTol = 1e-9L;     // a blocking side appended without pivoting
  static constexpr Real kRankTol = 1e-15L;       // reduced-Hessian pivots, relative
  static constexpr Real kSlopeTol = 1e-15L;      // gradient on unresolved directions, relative
  static constexpr Real kBlockTol = 1e-18L;      // rate that blocks, relative to |c| |dx|

  void begin(const QpView& p, const Eigen::Ref<const Eigen::VectorXd>& x) noexcept;
  Result walk(const QpView& p, Eigen::Ref<Eigen::VectorXd> x) noexcept;
  void hold(int k, int side) noexcept;
  void rebuild_basis(const QpView& p) noexcept;
  bool append_to_basis(const QpView& p, int k, int side) noexcept;
  void load_normal(const QpView& p, int k) noexcept;
  Real side_value(const QpView& p, int k, int side) const noexcept;
  Real constraint_value(const QpView& p, int k, const RVector& v) const noexcept;
  void project(const QpView& p) noexcept;
  void project_once(const QpView& p) noexcept;
  bool direction(const QpView& p, bool& ray) noexcept;
  void factor_hessian() noexcept;
  void minimiser_on_resolved(int r, int rank) noexcept;
  void zero_curvature_ray(int r, int rank) noexcept;
  Real ratio_test(const QpView& p, Real t_max, int& bk, int& bside) noexcept;
  bool held(int k, int side) const noexcept;
  void nnls_candidates(const QpView& p, double slack_tol) noexcept;
  void nnls_column(int i, Eigen::Ref<RVector> out) const noexcept;
  void nnls_reset() noexcept;
  void nnls_reflect(int j) noexcept;
  bool nnls_append(int i) noexcept;
  void nnls_pop() noexcept;
  void enter(int i) noexcept;
  void nnls_remove(int j) noexcept;
  void nnls_solve_passive() noexcept;
  void nnls_feasible_least_squares() noexcept;
  int nnls_entering() noexcept;
  static constexpr Real kNnlsCosineTol = 1e-12L;    // entering: smallest angle cosine
  static constexpr Real kNnlsResidualTol = 1e-18L;  // converged: |res| / max(1, |H x + g|)

  int n_cap_ = 0, m_cap_ = 0, n_ = 0, m_ = 0, rank_ = 0, steps_ = 0;
  bool h_zero_ = false;
  Real normal_scale_ = 1.0L;  // the largest normal |c| of the problem
  RMatrix H_, A_;          // the data in long double
  RVector g_;
  RMatrix Q_;              // basis [Y Z] (n x n)
  RMatrix W_;              // held normals, then their pivoted QR (R in the upper triangle)
  RVector col_norm_, tau_, work_;  // work_: Householder scratch (max(n, held) entries)
  int n_held_ = 0, held_cap_ = 0;
  std::vector<int> held_k_, held_side_, order_;
  std::vector<int> basis_k_, basis_side_;  // the side of each basis column
  std::vector<std::uint8_t> held_;         // per constraint: bit 0 lower held, bit 1 upper held
  RVector x_, c_, v_, z_, grad_, dir_, w_, e_, u_;
  RMatrix HZ_, K_, F_;  // scratch, the reduced Hessian, H = F Fᵀ
  int h_rank_ = 0;
  Real residual_ = 0.0L;
  int rebuilds_ = 0;
  std::vector<int> perm_, hperm_;
  // NNLS: candidates (constraint, +1 inward = lower / -1 = upper), u, flags, passive set and its
  // QR (NQ_: R above the diagonal, reflectors below; ntau_), right-hand side and residual.
  int n_cand_ = 0, q_pass_ = 0;
  std::vector<int> cand_k_, cand_dir_, set_;
  std::vector<std::uint8_t> in_set_, blocked_;
  RVector cand_u_, ls_z_, rhs_, qrhs_, ntau_;
  RMatrix NQ_, T_;  // T = Qᵀ N: every candidate's normal in the passive QR's coordinates
};

}  // namespace imacatch::qp
