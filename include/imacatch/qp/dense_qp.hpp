#pragma once
// Dense convex QP solver (Goldfarb-Idnani dual active set):
//
//   minimise 1/2 x'Hx + g'x   s.t.  lb <= x <= ub,   bl <= A x <= bu
//
// Method. The dual active-set method of Goldfarb & Idnani (Math. Prog. 27, 1983): start at the
// unconstrained minimum, repeatedly add the most violated constraint, dropping constraints whose
// multiplier would turn negative; every iterate is dual feasible, so the first primal-feasible
// iterate is optimal. The factorisation J = L^{-T} Q, Jᵀ N = [R; 0] is updated with Givens
// rotations (O(n^2) per change). Two-sided rows are two one-sided constraints of which at most one is
// in the working set; rows with bl == bu (and variables with lb == ub) are equalities.
//
// Semidefinite H. If H is not numerically positive definite (estimated 1/cond below pd_tol), H + eps I
// is factorised instead and the exact problem is recovered by proximal-point refinement:
// x_{k+1} = argmin 1/2 x'Hx + g'x + eps/2 |x - x_k|^2 over the constraints, warm-started round to
// round. Convexity: if H + eps_reg * max(1, max diag H) I is not positive definite the status is
// non_convex (the smallest eigenvalue of H is below -eps_reg relative to the scale). Adaptive
// weight: a cold solve with n > 24 starts at eps = eps_start (relative); whenever a round contracts
// slower than rho = |dx_k| / |dx_{k-1}| = 1/2, eps is divided by 100 and H + eps I refactorised,
// down to eps_min (or the smallest weight whose factorisation succeeds). Stop: the stationarity
// residual of the original problem eps |dx|_inf is below stat_tol * max(1, |g|_inf, max diag H)
// and the rounds contract (rho <= 1/2, or the geometric tail |dx| rho / (1 - rho) below
// x_tol * max(1, |x|_inf), or |dx| is at the round-off level 1e-13 * scale / eps * max(1, |x|_inf),
// which also exempts such rounds from the weight reduction). A round that does not contract (rho >= 0.9) is tested for
// unboundedness: d = dx / |dx|_inf with g·d < -cert_tol |g|_1, dᵀ H d max(1, |x|_inf) <=
// cert_tol |g·d| (no minimum along d within 1/cert_tol times the size of x) and every bound and
// row side non-decreasing along d within cert_tol * |row| is a ray (status unbounded). Still not converged after
// max_refine rounds at the smallest weight: ill_conditioned (x is not resolved); otherwise the
// caps give iteration_limit. After the last round one step of iterative refinement on the working
// set removes round-off from the active constraints.
//
// Polish (exact solve on the working set). Proximal rounds converge at the rate
// eps / (eps + lambda) along eigen-directions of curvature lambda, i.e. not at all for
// lambda << eps (P with eigenvalues below 1e-8 of the largest). When a round contracts slower
// than 1/2, and again when the final KKT check fails or a cap is hit, the equality-constrained
// QP on the working set W is solved with the original H by the null-space method, from the data
// (Householder QR of N_W, reduced Hessian Zᵀ H Z by pivoted Cholesky, directions of curvature at
// the round-off level kept fixed), followed by up to polish_steps (automatic: max(10, n / 4);
// proximal rounds on P with eigenvalues near eps slide the working set by tens of constraints
// between rounds) primal active-set corrections
// (the most violated constraint joins W, else the most negative inequality multiplier leaves).
// The result is accepted only as a KKT point: every constraint within feas_tol, inequality
// multipliers >= -polish_tol, |H x + g - N u|_inf <= polish_tol max(1, |H x|, |g|). A working set
// is polished at most once per solve (Info::polish_attempts; Info::polished when x came from it).
// Feasible polish: when that fails at a stalled round, a primal active-set method that stays
// feasible runs once per solve from the round's point (feasible within verify_tol; the rows
// the dual iteration skipped as round-off join its set first): steps to the minimiser on the
// set, or along a descent ray of zero curvature when the reduced Hessian leaves a gradient
// above polish_tol on such directions, stopped by the first blocking constraint (which joins
// the set); at the minimiser the most negative inequality multiplier leaves. Ends at a KKT
// point (stationarity within verify_tol, multipliers >= -polish_tol |u|), or fails on an
// unblocked ray, a full set, or polish_steps_feasible steps (automatic 4 n + 20).
// Cost O(n^3) per attempt (only in regularised or failed solves; may allocate Eigen's GEMM
// scratch for large n, like the blocked Cholesky). Restart: a regularised solve that still ends
// ill_conditioned or iteration_limit factorises H + eps I afresh (the Givens-updated factors drift
// over thousands of changes) and runs the rounds once more from its last working set and point,
// with a fresh iteration budget (Info::restarts).
//
// Caps (reported in Info): max_iter active-set changes over all rounds (default
// max(2000, 10 (n + m)), per run: a restart has its own), max_refine proximal rounds;
// Info::iterations (summed), Info::refinements.
//
// Verification (certified verdicts, imacatch/qp/kkt_check.hpp). An optimal x is checked before it
// is returned whenever it could be wrong: the
// factorised H (or H + eps I) has a condition estimate above 1e8 (trace of the inverse times
// max diag; semidefinite H at eps = 1e-6 reaches it from n = 100), or a round-off decision was
// taken in this solve (a skipped dependent row, a failed Farkas test), and always with
// verify_always (the CLI) or a non-optimal status. On the original (unscaled) data: primal
// violation (per unit row norm, relative to max(1, |b|)), stationarity |H x + g + y_bounds +
// Aᵀ y_rows|_inf relative to the largest of its terms (and 1) and multipliers on sides without a
// bound (same scale) must be below verify_tol, and the duality gap |f(x) - d(y)| / max(1, |f|, |d|)
// (d the dual objective, -1/2 x'Hx - support function of the constraints at y; it bounds the
// objective error) below gap_tol; else the status is ill_conditioned (Info::primal_residual,
// dual_residual, dual_sign_residual, duality_gap; -1 when not checked). A
// well-conditioned solve without such decisions is exact to round-off and skips the O(n m)
// check (it cost about a third of a planner-axis solve, BM_PlannerQpDense, and 7 % of the HQP).
//
// Degeneracy and infeasibility (every infeasible verdict is a Farkas certificate y checked on the
// original data by farkas_certified, kkt_check.hpp). Rows dependent on the working set (|Zᵀn| tiny in the Euclidean
// sense) are not added; a dependent equality must hold at x, a dependent inequality violated by
// less than infeas_tol is treated as redundant (round-off of duplicated data, e.g. HQP frozen
// rows). infeasible is only reported with a certificate: dependent, inconsistent equalities
// whose Farkas multipliers (1 for the row, -r on the equalities) pass the test below (else the
// row is only nearly parallel, e.g. a copy perturbed by 1e-7, and joins the working set), or,
// for a violated inequality k dependent on the working set with no multiplier to release, the
// Farkas multipliers lambda (1 for k, -r >= 0 for the working set, n_k = N_W r) must satisfy
// sum lambda_i rhs_i = gap > 0 and |sum lambda_i n_i|_1 max(1, |x|_inf) <= cert_tol * gap (a
// feasible point would have to lie 1/cert_tol times farther out than x). If the test fails the
// sign / dependency decision was round-off: the constraint with the smallest ratio among any
// r_j > 0 is dropped, or k is skipped for this solve (the final verification then decides).
//
// Warm start. The working set of the previous solve is re-added first (bounds and rows matched
// by index, also after a size change; dependent ones skipped); constraints whose multiplier
// comes out negative are then dropped (x moves to the minimiser of the reduced set), which
// restores dual feasibility, and the ordinary iteration continues. Any warm set is thus safe;
// a good one saves iterations.
//
// Scaling (settings.scaling, default on). Before solving, the KKT matrix K = [H Aᵀ; A 0] is
// equilibrated by Ruiz's iteration (D. Ruiz, "A scaling algorithm to equilibrate both rows and
// columns norms in matrices", RAL-TR-2001-034; as in OSQP, Stellato et al. 2020, without its cost
// scaling): every pass divides each row and column of K by the square root of its infinity norm
// (zero ones left alone, one pass's factor clamped to [1e-4, 1e4]), until every such norm is
// within scaling_tol of 1 or after scaling_iter passes. With D (variables) and E (rows) the solver
// works on H~ = D H D, g~ = D g, A~ = E A D, bounds lb / D, ub / D, rows E bl, E bu (infinite ones
// stay infinite), x = D x~, y_bounds = y~_bounds / D, y_rows = E y~_rows. The iteration's own
// decisions (most violated constraint, ratio and dependency tests, proximal rounds, polish) are
// taken on the scaled problem; every verdict is evaluated on the original data: the KKT check of
// an optimal x always runs, on the unscaled x, y (Info residuals are unscaled); an infeasibility
// certificate is tested with the unscaled multipliers (lambda_row E, lambda_bound / D, the same
// gap) and normals; a ray of unboundedness is D d~ tested on the original data; non_convex is the
// rule above applied to the original H. A scaled solve that ends without such a verified verdict
// (ill_conditioned, iteration_limit, or a scaled H that fails the convexity rule while H passes)
// is solved once more unscaled, warm started from its working set (Info::unscaled_retry), and
// that retry's optimal x is always KKT-checked (it follows a failed verdict). The
// scaling is recomputed only when H or A change (O(passes (n^2 + n m))); solves that change only
// g and bounds rescale those vectors. Not applied with Changes::H_is_leading_block (the nested
// factors would not nest after scaling). Allocates nothing after resize().
//
// Interior-point recovery (settings.interior_point, default on). A solve that still ends
// ill_conditioned or iteration_limit (after the polish, the restart and the unscaled retry) is
// solved again by InteriorPointQp (interior_point.hpp: Mehrotra predictor-corrector), on the
// Ruiz-scaled problem when scaling is on, then on the original data. Its point is returned as
// optimal only if it passes the same certified KKT check on the original data (verify_tol,
// gap_tol), first with the interior point's own multipliers, then after a crossover at slack
// tolerances 1e-9, 1e-7, 1e-5 (InteriorPointQp::crossover: x moved in long double onto the face of
// the constraints active at its x and to the minimiser there, multipliers by non-negative least
// squares, sides released while those leave a residual; qp/face_refinement.hpp); otherwise the
// active-set status and point stand.
// Info::interior_point says the result came from it, Info::ipm_iterations its steps. Rows
// parallel to 1e-7 are the case it exists for: the active-set iteration cannot form their
// working sets in double precision. The warm start keeps the active-set's working set.
//
// Multipliers use OSQP's sign convention: H x + g + y_bounds + Aᵀ y_rows = 0, with y > 0 where the
// upper side is active, y < 0 where the lower side is active, 0 when inactive.
//
// Real-time shape: resize(n, m) allocates everything; solve() does not allocate, throw or log
// (tested over 10,000 warm solves). Caveat: for n > 24 the Cholesky and the triangular inverse
// (J0 = L^{-T}, by halves with triangular matrix products) use Eigen's blocked kernels, which may
// take heap scratch for n above a few hundred (only when H changes).
// Reuse: the factorisation is kept while H is unchanged, the row norms while A is unchanged, and
// the equality phase (J1, R) while H, A and the set of equality rows are unchanged, so a solve
// that only changes g and the bounds skips all of them.
#include "imacatch/qp/interior_point.hpp"
#include "imacatch/qp/qp_view.hpp"
#include "imacatch/qp/status.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace imacatch::qp {

struct DenseQpSettings {
  int max_iter = -1;        // active-set changes per solve, over all refinement rounds;
                            // -1: automatic, max(2000, 10 (n + m))
  int max_refine = 500;     // proximal refinement rounds (semidefinite H only)
  double eps_reg = 1e-6;    // initial proximal weight, relative to max(1, max diag H)
  double eps_start = 1e-4;  // cold solves with n > 24: first proximal weight (relative)
  double eps_min = 1e-6;    // smallest proximal weight (relative), see the adaptive rule above;
                            // below eps_reg the multipliers lose accuracy (cond(H + eps I))
  double pd_tol = 1e-10;    // 1/cond(H) (estimated as max diag H * trace H^-1) below: semidefinite
  double stat_tol = 1e-13;  // refinement stop: eps*|dx|_inf <= stat_tol * max(|g|_inf, max diag H, 1)
                            // (the round-off floor of eps |dx| is ~ u cond(N) |H| |x|)
  double x_tol = 1e-9;      // ... and, for slowly contracting rounds, the estimated distance to the
                            // limit |dx| rho / (1 - rho) <= x_tol * max(1, |x|_inf)
  double feas_tol = 1e-10;  // primal violation accepted, per unit row norm, relative to max(1,|b|)
  double infeas_tol = 1e-8;  // a dependent row violated by less than this is redundant, not infeasible
  double dep_tol = 1e-12;   // |Z'n|^2 trace(H) / |n|^2 below which a row counts as dependent
                            // (its Euclidean sin^2 to the working set is then below dep_tol)
  double cert_tol = 1e-6;   // infeasibility and unboundedness certificates (see above)
  double verify_tol = 1e-6;  // final KKT check of an optimal x (else ill_conditioned): primal,
                             // stationarity and multiplier-sign residuals (kkt_check.hpp)
  double gap_tol = 1e-8;    // ... and the relative duality gap |f - d| / max(1, |f|, |d|), which
                            // bounds the relative objective error of a feasible x (weak duality)
  bool verify_always = false;  // run the KKT check after every solve (see Verification)
  bool polish = true;       // exact solve on the working set when proximal rounds stall or the
                            // KKT check fails (see Polish)
  double polish_tol = 1e-10;  // polish accepted: stationarity and multiplier signs, relative
  int polish_steps = -1;    // primal active-set corrections of the polish set per attempt;
                            // -1: automatic, max(10, n / 4)
  int polish_steps_feasible = -1;  // steps of the feasible polish (see Polish); -1: 4 n + 20
  bool warm_start = true;
  bool scaling = true;      // Ruiz equilibration before solving (see Scaling); hqp_settings()
                            // turns it off, AxisPlannerQp's solves (H_is_leading_block) are never
                            // scaled: the 1 kHz paths keep their cost
  int scaling_iter = 25;    // at most this many Ruiz passes
  double scaling_tol = 1e-2;  // ... stop when every row / column infinity norm is within this of 1
  bool interior_point = true;  // interior-point recovery of ill_conditioned / iteration_limit
                               // solves (see Interior-point recovery)
};

// Which side of a bound or row is in the working set.
enum class Active : std::int8_t { inactive = 0, lower = 1, upper = 2, equality = 3 };

class DenseQp {
public:
  DenseQp() = default;
  explicit DenseQp(int n, int m, const DenseQpSettings& settings = {});

  // Allocates workspace for problems up to n variables and m rows and sizes the owned problem data
  // (H = 0, g = 0, bounds and rows unbounded). Forgets the warm start.
  void resize(int n, int m);
  int n() const { return n_cap_; }
  int m() const { return m_cap_; }
  DenseQpSettings& settings() { return settings_; }
  const DenseQpSettings& settings() const { return settings_; }

  // Owned problem data (OSQP-like "update"): write into these between solves.
  // Touching the non-const H() marks the factorisation stale, A() the cached row norms.
  Eigen::MatrixXd& H() { h_dirty_ = true; return H_; }
  const Eigen::MatrixXd& H() const { return H_; }
  Eigen::VectorXd& g() { return g_; }
  Eigen::VectorXd& lb() { return lb_; }
  Eigen::VectorXd& ub() { return ub_; }
  Eigen::MatrixXd& A() { a_dirty_ = true; return A_; }
  Eigen::VectorXd& bl() { return bl_; }
  Eigen::VectorXd& bu() { return bu_; }
  const Eigen::VectorXd& g() const { return g_; }
  const Eigen::VectorXd& lb() const { return lb_; }
  const Eigen::VectorXd& ub() const { return ub_; }
  const Eigen::MatrixXd& A() const { return A_; }
  const Eigen::VectorXd& bl() const { return bl_; }
  const Eigen::VectorXd& bu() const { return bu_; }

  // Solves the owned problem. Never allocates, throws or logs.
  Status solve() noexcept;
  // What changed since the last solve (for external problems). H = false reuses the last
  // factorisation (H and its size unchanged); A = false reuses the row norms (A unchanged);
  // H_is_leading_block: H is the leading n x n block of the last factorised H, whose factor's
  // leading block is then reused (Cholesky factors nest).
  struct Changes {
    bool H = true;
    bool A = true;
    bool H_is_leading_block = false;
  };
  // Solves an external problem of size up to the capacity.
  Status solve(const QpView& problem, const Changes& changes) noexcept;
  Status solve(const QpView& problem, bool h_changed) noexcept {
    Changes c;
    c.H = h_changed;
    return solve(problem, c);
  }

  // Factorises H (size up to the capacity) ahead of solves that pass
  // Changes::H_is_leading_block (e.g. receding horizons whose H is a leading block of this one).
  Status prefactor(const Eigen::Ref<const Eigen::MatrixXd>& H) noexcept;

  // Forget the working set and solution used for warm starting.
  void reset_warm_start() noexcept;

  // Results of the last solve (vectors are capacity-sized; the first n / m entries are valid).
  Eigen::Ref<const Eigen::VectorXd> x() const { return x_.head(n_); }
  Eigen::Ref<const Eigen::VectorXd> y_bounds() const { return y_bounds_.head(n_); }
  Eigen::Ref<const Eigen::VectorXd> y_rows() const { return y_rows_.head(m_); }
  // Working set: entry k < n is bound k, entry n + i is row i.
  Active active(int k) const { return state_[static_cast<std::size_t>(k)]; }
  int active_count() const { return q_; }
  const Info& info() const { return info_; }

private:
  Status solve_core(const QpView& p, const Changes& changes) noexcept;
  Status solve_scaled(const QpView& p, const Changes& changes) noexcept;
  Status interior_point_recovery(const QpView& p, bool use_scaled, Status status) noexcept;
  bool accept_interior_point(const QpView& p, bool use_scaled) noexcept;
  void equilibrate(const QpView& p) noexcept;
  void scale_vectors(const QpView& p) noexcept;
  void unscale_results(const QpView& p) noexcept;
  bool convex_by_rule(const Eigen::Ref<const Eigen::MatrixXd>& H) noexcept;
  double x_inf_unscaled() const noexcept;
  Status validate(const QpView& p, bool h_changed, bool a_changed) noexcept;
  Status factorize(const QpView& p) noexcept;
  bool cholesky_inverse(const Eigen::Ref<const Eigen::MatrixXd>& H, double shift,
                        double min_pivot2) noexcept;
  bool reduce_proximal_weight(const QpView& p) noexcept;
  Status proximal_solve(const QpView& p, int& iters) noexcept;
  bool unbounded_ray(const QpView& p) noexcept;
  bool kkt_verified(const QpView& p) noexcept;
  bool polish(const QpView& p) noexcept;
  bool polish_attempted() const noexcept;
  double working_set_signature() const noexcept;
  bool householder_qr(const QpView& p) noexcept;
  void apply_q(Eigen::Ref<Eigen::VectorXd> v, bool transpose) noexcept;
  int pivoted_cholesky(Eigen::Ref<Eigen::MatrixXd> M) noexcept;
  bool polish_point(const QpView& p, bool correction_only = false) noexcept;
  void polish_violated(const QpView& p, int& pk, int& pside) noexcept;
  double polish_multipliers(const QpView& p) noexcept;
  void accept_polished() noexcept;
  void polish_ray() noexcept;
  double polish_ratio(const QpView& p, double t_max, int& pk, int& pside) noexcept;
  double start_violation(const QpView& p) noexcept;
  void add_to_polish_set(int k, int side) noexcept;
  void remove_from_polish_set(int j) noexcept;
  int most_negative_multiplier() const noexcept;
  bool feasible_polish(const QpView& p) noexcept;
  Status conclude(const QpView& p, Status status) noexcept;
  Status gi_solve(const QpView& p, int& iters, bool reuse_equalities) noexcept;  // on g_eff_
  // gi_solve's steps.
  void start_point(bool reuse_equalities) noexcept;
  void update_noise() noexcept;
  double feas_tol_of(int k, double b) const noexcept;
  bool force_add(const QpView& p, int k, int side, bool near_dependent = false) noexcept;
  Status equality_phase(const QpView& p, bool reuse_equalities) noexcept;
  void warm_start_set(const QpView& p) noexcept;
  void most_violated(const QpView& p, int& pk, int& pside) noexcept;
  Status satisfy(const QpView& p, int pk, int pside, int& iters, int& refined_for) noexcept;
  Status gi_iterations(const QpView& p, int& iters) noexcept;
  void save_warm_start() noexcept;
  bool add_to_working_set(int k, int side) noexcept;       // updates J, R with d_
  void drop_from_working_set(int pos) noexcept;
  void compute_d(const QpView& p, int k, int side) noexcept;  // d = Jᵀ n_k
  void compute_step(int q) noexcept;                          // z = J2 d2, r = R^{-1} d1
  double row_dot(const QpView& p, int k, const Eigen::VectorXd& v) const noexcept;
  double rhs(int k, int side) const noexcept { return side > 0 ? lo_[k] : -up_[k]; }
  void refine_working_set(const QpView& p) noexcept;
  bool farkas_certificate(const QpView& p, int pk, int pside) noexcept;
  void finish(const QpView& p) noexcept;

  DenseQpSettings settings_{};
  int n_cap_ = 0, m_cap_ = 0;
  int n_ = 0, m_ = 0;          // size of the current / last problem
  int fact_n_ = -1;            // size the factorisation belongs to
  bool h_dirty_ = true;
  bool a_dirty_ = true;
  int norm_n_ = -1, norm_m_ = -1;  // size the cached row norms belong to
  // The equality phase (J1, R's leading block) is reused while H, A and the pattern of equality
  // rows are unchanged: across proximal rounds, and across solves that change only g / bounds.
  bool eq_valid_ = false;
  int eq_n_ = -1, eq_m_ = -1;
  bool regularized_ = false;
  double eps_ = 0.0;           // current proximal weight (absolute)
  double eps_floor_ = 0.0;     // smallest weight allowed for this factorisation
  double h_scale_ = 1.0;       // max(1, max diag H)
  int max_iter_ = 2000;        // the cap of this solve (settings or automatic)
  double h_cond_ = 0.0;        // condition estimate of the factorised H + shift I
  bool round_off_decisions_ = false;  // this solve skipped a row or overrode a Farkas test
  bool polished_ = false;      // x came from the exact solve on the working set (polish)
  int polish_q_ = -1;          // working set of the last polish attempt (size and signature)
  double polish_sig_ = 0.0;
  double h_trace_ = 1.0;       // trace(H + eps I) ~ lambda_max, for the dependency test
  double noise_ = 0.0;         // round-off allowance of the current x (update_noise)

  // Scaling (see the header): factors, scaled problem, unscaled row norms and results.
  const QpView* orig_ = nullptr;  // the unscaled problem during a scaled solve, else null
  bool core_scaled_ = false;      // the cached factorisation / row norms belong to scaled data
  bool nonconvex_unscaled_ = false;  // the original H failed the convexity rule (this solve)
  int scale_n_ = -1, scale_m_ = -1;  // size the scaling belongs to (-1: recompute)
  int scaling_passes_ = 0;
  Eigen::MatrixXd Hs_, As_;
  Eigen::VectorXd D_, E_, gs_, lbs_, ubs_, bls_, bus_, norm0_;
  Eigen::VectorXd xu_, hxu_, ybu_, yru_, axu_;
  Eigen::VectorXd kkt_work_;  // kkt_check.hpp scratch (2 n + m)

  // Owned problem.
  Eigen::MatrixXd H_, A_;
  Eigen::VectorXd g_, lb_, ub_, bl_, bu_;

  // Workspace (capacity-sized).
  Eigen::MatrixXd J0_, J_, R_;
  Eigen::MatrixXd QR_, Z_, HZ_;        // polish: Householder QR of N_W, null-space basis, H Z
  Eigen::VectorXd tau_, work_, pw_, xp_;  // polish: reflector scalars, scratch, solution, point
  std::vector<int> perm_;              // polish: pivot order of the reduced Hessian
  std::vector<int> ps_k_, ps_side_;    // polish: its working set (a copy of the solver's, corrected)
  int ps_q_ = 0;
  int ps_rank_ = 0;                    // polish: resolved directions of the reduced Hessian
  double ps_slope_ = 0.0;              // ... and |e|_inf, the gradient left on the others
  Eigen::VectorXd pe_, pd_;            // feasible polish: e / ray coordinates, step direction
  std::vector<std::uint8_t> ps_in_;    // feasible polish: constraint k in the polish set
  bool feasible_polish_tried_ = false;
  Eigen::VectorXd x_, xc_, g_eff_, d_, z_, r_, u_, tmp_, w_, dir_;
  Eigen::VectorXd lo_, up_, norm_;     // per constraint k in [0, n+m)
  Eigen::VectorXd y_bounds_, y_rows_;
  std::vector<int> act_k_;             // working set: constraint index
  std::vector<int> act_side_;          // +1: n = a_k (lower or equality), -1: n = -a_k (upper)
  std::vector<Active> state_;          // per constraint k
  std::vector<std::uint8_t> skip_;      // redundant rows within infeas_tol (this solve)
  std::vector<std::uint8_t> kind_;     // 0 free, 1 one/two-sided inequality, 2 equality, 3 ignored
  std::vector<int> warm_k_, warm_side_;
  int q_ = 0, n_eq_ = 0;
  int warm_count_ = 0;
  int warm_n_ = -1;
  bool have_x_ = false;
  Info info_{};
  bool verify_retry_ = false;  // in the unscaled retry of a failed scaled solve (always checked)
  InteriorPointQp ipm_;        // interior-point recovery (capacity n, m)
  Eigen::VectorXd ipm_norm_;   // row norms of the original A for its KKT check
};

}  // namespace imacatch::qp
