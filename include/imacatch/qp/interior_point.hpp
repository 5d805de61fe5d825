#pragma once
// Dense primal-dual interior-point QP solver (Mehrotra predictor-corrector), the recovery method
// of DenseQp (issue 21) for the problems its active-set iteration cannot resolve: rows parallel
// to 1e-7, whose working sets the dual method cannot form in double precision.
//
//   minimise 1/2 x'Hx + g'x   s.t.  lb <= x <= ub,   bl <= A x <= bu
//
// Formulation. Every finite side of a bound or row is an inequality with a slack and a dual:
// lower c x - l = s_l >= 0 (z_l >= 0), upper u - c x = s_u >= 0 (z_u >= 0); bounds and rows with
// equal sides are equalities c x = e with a free multiplier lambda. Stationarity:
//   H x + g - sum_k c_k v_k = 0,   v_k = z_l,k - z_u,k (inequalities), lambda_k (equalities).
// Newton step. With w_k = z_l/s_l + z_u/s_u the step solves the reduced KKT system
//   [M  Eᵀ; E  0] [dx; -dlambda] = [rho; -r_e],   M = H + Cᵀ diag(w) C + delta I,
// by the Cholesky factor M = L Lᵀ and the Schur complement S = (L^{-1}Eᵀ)ᵀ (L^{-1}Eᵀ) + delta_e I
// (Cholesky; delta_e keeps redundant equalities factorisable), both in long double: near rows
// parallel to 1e-7 M's condition passes 1e16 long before convergence (double factors: 84 of the
// 108 near_parallel problems recovered instead of 92, at a seventh of the cost). delta = reg
// max(1, max diag H), delta_e = reg_eq max(1, max diag S), each raised by 100 until the factor
// exists; reg_eq is small (1e-18) because near-parallel equalities carry constraints of size 1e-7
// that a larger shift erases. Two steps of iterative refinement against the unregularised M0.
// delta, delta_e only shape the direction: the residuals that decide convergence are those of
// the unregularised problem. Mehrotra's predictor (complementarity target 0) gives the centring
// sigma = (mu_aff / mu)^3; the corrector adds the second-order term ds_aff dz_aff; a collapsed
// step (alpha below 1e-10) is retried as a pure centring step. Step lengths: a fraction
// step_fraction of the distance to the boundary, one for primal and dual when H couples them,
// separate ones when H = 0 (an LP).
// Start (Mehrotra): from x = 0 clipped into the bounds with unit slacks and duals, one full
// affine Newton step, then slacks and duals shifted positive (meant for scaled data, as
// DenseQp's Ruiz-equilibrated problem); infeasible start, the residuals fall with the steps.
// Stop (optimal): primal residual (per side, relative to max(1, |b|)), stationarity relative to
// max(1, |g|, |H x|, |Cᵀ v|) and the complementarity s'z / max(1, |f|) all below tol. Else
// iteration_limit after max_iter steps, or ill_conditioned when the step collapses or the
// factorisation fails at the largest regularisation; the point returned is then the best one
// seen (smallest of the three residuals' maximum). No infeasibility or unboundedness verdicts:
// DenseQp uses this only to recover points, and certifies them itself.
// Crossover (crossover()): x moved onto the face of the constraints active at the final x and
// the minimiser of f there, then multipliers by non-negative least squares on the constraints
// active at the new x, both in long double (FaceRefinement, qp/face_refinement.hpp).
//
// Real-time shape: resize(n, m) allocates everything; solve() and crossover() do not throw or
// log, and allocate nothing for small problems (Eigen's blocked Cholesky may take heap scratch
// for n above a few hundred). Cost per step O(sum_i nnz_i n + n^3 + n^2 m_e) in long double (M
// is accumulated row by row, skipping zeros): 1.1-4.3 s at n = 400 (20-65 steps, one problem
// per generator class); only failed DenseQp solves pay it. Memory: about 4 n^2 long doubles.
#include "imacatch/qp/face_refinement.hpp"
#include "imacatch/qp/qp_view.hpp"
#include "imacatch/qp/status.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace imacatch::qp {

struct InteriorPointSettings {
  int max_iter = 200;
  double tol = 1e-12;            // primal, stationarity and complementarity, relative
  double reg = 1e-12;            // delta: primal regularisation, relative to max(1, max diag H)
  double reg_eq = 1e-18;         // delta_e: equality regularisation, relative to max diag S
  double step_fraction = 0.995;  // fraction of the step to the boundary
};

struct InteriorPointInfo {
  Status status = Status::not_solved;
  int iterations = 0;
  double mu = 0.0;                 // s'z / number of inequality sides
  double primal_residual = 0.0;    // see Stop
  double dual_residual = 0.0;
  double complementarity = 0.0;
  double objective = 0.0;
};

class InteriorPointQp {
public:
  InteriorPointQp() = default;
  InteriorPointQp(int n, int m) { resize(n, m); }
  void resize(int n, int m);
  int n() const { return n_cap_; }
  int m() const { return m_cap_; }
  InteriorPointSettings& settings() { return settings_; }

  // Solves p (sizes up to the capacity; at most n equalities, else invalid_input). Multipliers
  // in OSQP's convention, as DenseQp's.
  Status solve(const QpView& p) noexcept;
  Eigen::Ref<const Eigen::VectorXd> x() const { return x_.head(n_); }
  Eigen::Ref<const Eigen::VectorXd> y_bounds() const { return yb_.head(n_); }
  Eigen::Ref<const Eigen::VectorXd> y_rows() const { return yr_.head(m_); }
  const InteriorPointInfo& info() const { return info_; }
  // Moves x from the interior point's onto the face of the constraints active there (slack below
  // slack_tol per unit row norm, relative to max(1, |b| / |a|)) and replaces the multipliers by
  // non-negative least squares on the constraints active at the new x (see the crossover in the
  // source); false if the least squares did not converge (x, y are then its last iterate: the
  // caller certifies them either way).
  bool crossover(const QpView& p, double slack_tol) noexcept;

private:
  // The factors in long double (64-bit mantissa): near rows parallel to 1e-7, M's condition
  // passes 1e16 long before the interior point converges.
  using Real = long double;
  using FactorMatrix = Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>;
  using FactorVector = Eigen::Matrix<Real, Eigen::Dynamic, 1>;
  static constexpr int kRefinementSteps = 2;
  static constexpr double kMinStep = 1e-10;  // a step below this has collapsed
  enum Kind : std::int8_t { none = 0, lower = 1, upper = 2, both = 3, equality = 4 };

  void classify(const QpView& p) noexcept;
  void start_point(const QpView& p) noexcept;
  void constraint_values(const QpView& p, const Eigen::VectorXd& x) noexcept;
  void residuals(const QpView& p) noexcept;
  bool converged(const QpView& p) noexcept;
  bool factorize(const QpView& p) noexcept;
  void add_row_weights(const QpView& p, Eigen::Ref<FactorMatrix> M) noexcept;
  void apply_factors(Eigen::Ref<Eigen::VectorXd> r1, Eigen::Ref<Eigen::VectorXd> r2) noexcept;
  void equality_product(const QpView& p, const Eigen::Ref<const Eigen::VectorXd>& v,
                        Eigen::Ref<Eigen::VectorXd> out) const noexcept;
  void add_equality_transpose(const QpView& p, const Eigen::Ref<const Eigen::VectorXd>& l,
                              Eigen::Ref<Eigen::VectorXd> out) const noexcept;
  void solve_reduced(const QpView& p) noexcept;
  void solve_newton(const QpView& p, const Eigen::VectorXd& rcl, const Eigen::VectorXd& rcu) noexcept;
  double max_step(bool primal, bool dual) const noexcept;
  void step_lengths(double& alpha_p, double& alpha_d) const noexcept;
  double complementarity_after(double alpha) const noexcept;
  void take_step(double alpha_p, double alpha_d) noexcept;
  void multipliers() noexcept;
  void crossover_candidates(const QpView& p, double slack_tol) noexcept;
  bool mehrotra_start(const QpView& p) noexcept;
  void direction(const QpView& p, bool centre_only) noexcept;
  double merit() const noexcept;
  void save_best() noexcept;
  // f(k, s, z, lo, up) for every inequality side k (lower and upper sides in turn).
  template <class F>
  void for_each_side(F&& f) noexcept {
    for (int k = 0; k < n_ + m_; ++k) {
      const Kind kind = kind_[static_cast<std::size_t>(k)];
      if (kind == lower || kind == both) f(k, sl_[k], zl_[k], lo_[k], up_[k]);
      if (kind == upper || kind == both) f(k, su_[k], zu_[k], lo_[k], up_[k]);
    }
  }

  InteriorPointSettings settings_;
  InteriorPointInfo info_;
  int n_cap_ = 0, m_cap_ = 0, n_ = 0, m_ = 0;
  int n_sides_ = 0;       // inequality sides
  int m_eq_ = 0;          // equalities
  std::vector<Kind> kind_;   // per constraint k (k < n: bound k, else row k - n)
  std::vector<int> eq_k_;    // constraint of each equality
  Eigen::VectorXd lo_, up_;  // sides per constraint (the equality value in lo_)
  Eigen::VectorXd x_, cx_;   // x and C x (bounds: x, rows: A x)
  Eigen::VectorXd sl_, su_, zl_, zu_, lam_;  // slacks and duals per constraint
  Eigen::VectorXd rd_, rpl_, rpu_, re_;  // residuals: stationarity, lower, upper, equality
  Eigen::VectorXd w_, h_, rho_, t_, dlam_, rhs_e_;
  Eigen::VectorXd dx_, dcx_, dsl_, dsu_, dzl_, dzu_;  // the step
  Eigen::VectorXd lam_e_, rhs2_, wcx_;  // per equality: dlambda, refinement residual; w C dx
  Eigen::VectorXd rcl_, rcu_, v_, tmp_n_;
  FactorMatrix M_, G_, S_;      // M = L Lᵀ, L^{-1} Eᵀ, S
  FactorVector fa_, fb_, fr_;   // right-hand sides of the factor solves; one row of A
  Eigen::VectorXd yb_, yr_;
  double delta_ = 0.0;
  bool separate_steps_ = false;  // H = 0: primal and dual step lengths apart
  Eigen::VectorXd best_x_, best_v_;  // the point of the smallest merit so far
  double best_merit_ = 0.0;
  InteriorPointInfo best_info_;
  // Crossover: the candidate sides at the interior point's x (constraint, side +1 lower / -1
  // upper / 0 equality), the face refinement and multipliers (long double), and that x.
  static constexpr double kFaceSlackTol = 1e-9;  // active at the refined x
  static constexpr int kReleaseRounds = 20;      // release steps when the NNLS leaves a residual
  static constexpr double kReleaseTol = 1e-13;   // ... above this relative residual
  int n_cand_ = 0;
  std::vector<int> cand_k_, cand_side_;
  FaceRefinement face_;
  Eigen::VectorXd ipm_x_, last_x_;  // the interior point's x; the last crossover's
  int last_cand_count_ = -1;        // its candidate count (-1: none since solve)
  bool last_converged_ = false;
};

}  // namespace imacatch::qp
