#pragma once
// Structured exact solver for one axis of the velocity-matching planner QP
// (eq:general_QP_formulation; the problem is stated in axis_planner_qp.hpp).
//
// Form. In scaled positions y_i = (p_i - x_0) / dt (p_i = position after sample i; y_0 = 0 and
// y_T = (x_o - x_0) / dt fixed by the catch equality) every constraint is local:
//   position box  y_i                          (i = 1..T-1),
//   velocity box  v_i = y_{i+1} - y_i          (i = 0..T-1),
//   acceleration  v_i - v_{i-1} = y_{i+1} - 2 y_i + y_{i-1}   (v_{-1} = v_prev),
// and the cost 1/2 (v_{T-1} - v_o)^2 + rho/2 sum (v_i - v_{i-1})^2 is a pentadiagonal quadratic
// in the T - 1 free y. This is the same problem as the dense velocity form (a change of
// variables), so it has the same unique optimum.
//
// Method: the dual active-set method of Goldfarb & Idnani (as DenseQp), but every step solves the
// KKT system of the working set, [H C'; C 0], ordered in blocks from the catch backwards (each
// free y followed by the multipliers of the rows whose earliest free variable it is). That
// matrix has a small profile (rows <= ~10 wide), and an LDL' factorisation without pivoting
// exists while the working set is independent (every leading block is itself the KKT matrix of
// a subset of rows over the variables they touch); a change of the working set refactorises
// only the blocks from the changed one on. A block's rows depend only on its distance to the
// catch and on the working set there, so the factor of the unchanged blocks is also kept from
// tick to tick: a warm re-plan whose working set carries over costs one refactorisation of the
// last block, two triangular solves (with one step of iterative refinement) and a scan of the
// rows, O(T). Warm start as in DenseQp: the previous working set at once (dependent rows
// skipped), rows with wrong-sign multipliers dropped; then (whatever the start: a carried-over,
// guessed or empty working set) primal-dual active-set sweeps: all violated rows join and all
// wrong-sign rows leave at once, re-solved, while that changes more than two rows and fewer than
// the sweep before (at most 8 sweeps, their own budget); the Goldfarb-Idnani iteration then
// starts dual feasible from their result and certifies it. The result is
// returned as optimal only after the KKT conditions are checked on the final working set:
// primal feasibility (feas_tol, relative to max(1, |bound|) in the row's own unit) and the signs
// of the multipliers (dual_tol).
//
// Warm start: the working set is stored by time-to-go (samples before the catch), so it carries
// over as the receding horizon shrinks; set_working() / guess_working_set() replace it.
//
// Scope: T >= 2, a_max > 0, v_max > 0, a non-degenerate box containing the target. Outside it,
// and when the iteration meets a dependent row, does not settle within max_iter or finds the
// problem infeasible, solve() returns not_solved / iteration_limit / infeasible and the caller
// uses DenseQp, which is general and decides infeasibility (AxisPlannerQp does this).
// Allocates only in the constructor.
#include "imacatch/qp/axis_planner_problem.hpp"
#include "imacatch/qp/status.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

namespace imacatch::qp {

struct AxisBandedSettings {
  // Working-set solves per call before giving up (to the dense fallback, whose solve costs about
  // as much as 100 of them at T = 70).
  int max_iter = 100;
  double feas_tol = 1e-10;   // accepted violation, relative to max(1, |bound|)
  double dual_tol = 1e-10;   // accepted wrong-sign multiplier, relative to max(1, |v_o|, |v_prev|)
};

// Constraint families, in the order used by working() / set_working().
enum class AxisRow : std::int8_t { position = 0, velocity = 1, acceleration = 2 };

class AxisBandedQp {
public:
  explicit AxisBandedQp(int T_max = 100, const AxisBandedSettings& settings = {});

  // optimal: the certified optimum is in v(). not_solved: outside the scope above.
  // iteration_limit: no certified optimum (cycling, dependent working set or max_iter).
  // invalid_input: T outside [1, T_max], dt <= 0, rho <= 0, NaN. Never allocates or throws.
  Status solve(const AxisPlannerProblem& p) noexcept;

  Eigen::Ref<const Eigen::VectorXd> v() const { return v_.head(T_); }  // v_0..v_{T-1}
  const Info& info() const { return info_; }  // objective: the planner cost
  int capacity() const { return T_max_; }
  AxisBandedSettings& settings() { return settings_; }

  // Working set by time-to-go j (0 = the last sample, position rows j >= 1):
  // +1 lower side, -1 upper side, 0 inactive.
  int working(AxisRow row, int j) const noexcept;
  void set_working(AxisRow row, int j, int side) noexcept;
  void reset_warm_start() noexcept;
  // Replaces the working set by the constraints that the velocity sequence v (v_0..v_{T-1} of
  // problem p; e.g. a closed-form kinematic envelope) meets with equality (relative tol), the
  // warm start of a first plan. Invalid input leaves the working set empty.
  void guess_working_set(const AxisPlannerProblem& p, Eigen::Ref<const Eigen::VectorXd> v,
                         double tol = 1e-9) noexcept;

private:
  struct Row {  // one constraint in the free variables: sum coef * y[var] + c0
    int var[3];
    double coef[3];
    int count;
    double c0;
  };
  Row make_row(int type, int i) const noexcept;
  bool bounds(int type, double& lo, double& up) const noexcept;
  int block_of(int type, int i) const noexcept;  // KKT block of a row (see the .cpp)
  int natural(int type, int j) const noexcept;   // time-to-go -> natural row index
  unsigned signature(int block) const noexcept;  // working-set rows of a block
  bool refactor(int from_block) noexcept;
  // solve's steps.
  Status load_problem(const AxisPlannerProblem& p) noexcept;
  double build_cost(const AxisPlannerProblem& p) noexcept;
  Status warm_start(const AxisPlannerProblem& p, double dtol, int& iters) noexcept;
  int wrong_sign_rows(double dtol) const noexcept;
  int drop_wrong_sign_rows(double dtol) noexcept;
  int sweep_additions(bool apply, int& first) noexcept;
  Status active_set_sweeps(const AxisPlannerProblem& p, double dtol, int& solves) noexcept;
  Status dual_iterations(double dtol, double htrace, int& iters, bool& changed) noexcept;
  Status add_row(int pt, int pi, int pside, double htrace, int& iters) noexcept;
  Status polish(double dtol) noexcept;
  double store_solution(const AxisPlannerProblem& p) noexcept;
  // refactor's steps.
  void push_row(int type, int i, int& N) noexcept;
  void order_rows(int from_block) noexcept;
  bool fill_kkt(int r_start) noexcept;
  bool factor_rows(int r_start) noexcept;
  void kkt_solve(Eigen::VectorXd& x, int start = 0) const noexcept;
  bool solve_eqp(bool from_current = false, bool refine = true) noexcept;
  void refine_step() noexcept;
  bool most_violated(int& type, int& i, int& side) noexcept;
  template <class Visit>
  void for_each_violated(Visit&& visit) noexcept;

  AxisBandedSettings settings_;
  int T_max_ = 0;
  // Problem of the current solve.
  int T_ = 0, nf_ = 0;
  double Y_ = 0.0, box_lo_ = 0.0, box_up_ = 0.0, vmax_ = 0.0, dv_ = 0.0, vp_ = 0.0;
  bool has_box_ = false, has_vel_ = false, has_acc_ = false;
  Eigen::VectorXd h0_, h1_, h2_, g_;  // pentadiagonal H and gradient over the free y
  // Working set (by time-to-go), the one at entry (restored on failure), multipliers.
  std::array<std::vector<std::int8_t>, 3> ws_, ws_saved_, ws_sweep_;
  std::array<std::vector<double>, 3> u_;  // >= 0 on the active side
  // KKT in profile storage: row r holds columns first_[r]..r at off_[r]; blocks from the catch.
  std::vector<int> first_, off_, blk_pos_, row_type_, row_j_;
  std::vector<unsigned> sig_;         // per block: the working-set rows it was built with
  std::vector<Row> tmp_row_;
  std::vector<std::uint8_t> dead_;    // multiplier rows dropped as dependent
  int N_ = 0;
  int fact_nf_ = 0;                   // blocks of the current factor
  double fact_rho_ = -1.0;
  bool allow_drop_ = false;
  Eigen::VectorXd K_, L_, Dinv_, rhs_, z_, res_, tmp_;
  Eigen::VectorXd y_, yfull_, v_;
  Info info_{};
};

}  // namespace imacatch::qp
