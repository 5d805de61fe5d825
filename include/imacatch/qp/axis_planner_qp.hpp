#pragma once
// One Cartesian axis of the velocity-matching planner QP (paper eq:general_QP_formulation, which is
// separable per axis): variables v_0..v_{T-1}, the velocities over T = t_c / dt_p planner samples.
//
//   minimise  1/2 (v_{T-1} - v_o)^2 + rho/2 sum_{i=0}^{T-1} (v_i - v_{i-1})^2   (v_{-1} = v_prev)
//   s.t.      dt sum_i v_i = x_o - x_0                             (catch position, hard)
//             x_min <= x_0 + dt sum_{j<=i} v_j <= x_max             (position box, i = 0..T-1)
//             -v_max <= v_i <= v_max                                (velocity box, eq:vel_lim_plan)
//             -dt a_max <= v_i - v_{i-1} <= dt a_max               (acceleration box)
//
// The rho term (acceleration smoothing) makes H positive definite and the solution unique.
// Structure used: (1) separability: six axes cost six T-sized solves, not one 6T-sized one;
// (2) internally time-reversed variables, so H for any T is the leading block of H for T_max
// and one Cholesky factor (computed when rho changes) serves every horizon; (3) constraints keep
// their index as the horizon shrinks, so the previous tick's working set warm-starts the next;
// (4) A is rebuilt (and its row norms recomputed) only when T or dt changes.
// Solvers: first the closed form of axis_closed_form.hpp (only acceleration rows and the terminal
// velocity row active: a clipped line of accelerations from a few 2x2 solves and an O(T) check,
// the optimum itself when it is a KKT point); then AxisBandedQp (axis_banded_qp.hpp: the same problem in scaled positions, where
// every constraint is local, solved by a primal-dual active set on a banded KKT system, O(T) per
// working-set change, warm-started by time-to-go); if that does not certify an optimum (outside
// its scope, infeasible problems, a dependent working set, no convergence) DenseQp
// (Goldfarb-Idnani) on the T-variable velocity problem, whose final working set then seeds the
// structured solver's next warm start. Both return the same unique optimum (tested to 1e-8).
#include "imacatch/qp/axis_banded_qp.hpp"
#include "imacatch/qp/axis_closed_form.hpp"
#include "imacatch/qp/axis_planner_problem.hpp"
#include "imacatch/qp/dense_qp.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <vector>

namespace imacatch::qp {

// The same problem in DenseQp form: rows = [catch equality; T position rows; T acceleration rows],
// bounds = velocity box. Allocating (for dumps and tests).
struct DenseProblem {
  Eigen::MatrixXd H, A;
  Eigen::VectorXd g, lb, ub, bl, bu;
  double constant = 0.0;  // objective constant: the dense objective + constant = planner cost
};
DenseProblem axis_planner_dense_form(const AxisPlannerProblem& p);
// Block-diagonal stack of several problems (e.g. the six axes of one planner tick, variables
// axis-major), for dumping the whole eq:general_QP_formulation QP as one file.
DenseProblem stack_block_diagonal(const std::vector<DenseProblem>& parts);

// Which solver a solve() used.
enum class AxisPlannerPath : std::int8_t { none = 0, structured = 1, dense = 2, closed_form = 3 };

class AxisPlannerQp {
public:
  explicit AxisPlannerQp(int T_max = 100, const DenseQpSettings& settings = {});

  // false: always DenseQp (the reference path, e.g. for comparisons). Default true: the closed
  // form, then AxisBandedQp, then DenseQp.
  void set_structured(bool on) noexcept { structured_ = on; }
  bool structured() const noexcept { return structured_; }
  AxisPlannerPath last_path() const noexcept { return path_; }
  const AxisBandedQp& structured_solver() const { return banded_; }
  // Warm start of the structured path from a velocity guess (see AxisBandedQp).
  void guess_working_set(const AxisPlannerProblem& p, Eigen::Ref<const Eigen::VectorXd> v) noexcept {
    banded_.guess_working_set(p, v);
  }

  // Solves one axis. No allocation (a new rho re-factorises, O(T_max^3)). Returns invalid_input
  // for T outside [1, T_max], dt <= 0, rho <= 0, NaN; infeasible if the catch position cannot be
  // reached within the limits. closed_form = false: the caller has just tried try_closed_form(p).
  Status solve(const AxisPlannerProblem& p, bool closed_form = true) noexcept;
  // The closed-form path alone (structured mode only): true if it certified the optimum, which is
  // then in v() (path closed_form); false changes nothing.
  // clip = false: the unclipped line only (a cheap refusal; see solve_axis_closed_form), as
  // solve() tries it; clip = true also acceleration ramps (for a cold start, e.g. a first plan).
  bool try_closed_form(const AxisPlannerProblem& p, bool clip = false) noexcept;
  // After a try_closed_form(p, ...) refusal whose line settled on its clip pattern but violates
  // a velocity or position row (AxisClosedForm::relaxed): the rows that line, clipped to the
  // velocity box, meets with equality become the structured solver's warm start, and true.
  // Otherwise false and nothing changes.
  bool guess_relaxed_working_set(const AxisPlannerProblem& p) noexcept;
  // The side of the velocity box that relaxed line cuts: +1 above +v_max only, -1 below -v_max
  // only; 0 for both sides, neither, or no such refusal of p.
  int relaxed_box_side(const AxisPlannerProblem& p) const noexcept;

  Eigen::Ref<const Eigen::VectorXd> v() const { return v_.head(T_); }  // v_0..v_{T-1}
  // Of the last solve (either path): status, iterations (working-set solves on the structured
  // path, active-set changes on the dense one), objective in the dense form (cost() - constant),
  // solve_time_s (including a structured attempt that fell back).
  const Info& info() const { return info_; }
  double cost() const { return info_.objective + constant_; }
  int capacity() const { return T_max_; }
  void reset_warm_start() noexcept {
    qp_.reset_warm_start();
    banded_.reset_warm_start();
  }

private:
  void import_dense_working_set(int T) noexcept;
  void set_closed_form_working_set(const AxisClosedForm& cf, int T) noexcept;

  int T_max_;
  DenseQp qp_;
  AxisBandedQp banded_;
  Info info_{};
  bool structured_ = true;
  AxisPlannerPath path_ = AxisPlannerPath::none;
  Eigen::MatrixXd H_, A_;
  Eigen::VectorXd g_, lb_, ub_, bl_, bu_, v_, cf_v_;
  int last_T_ = -1;
  int T_ = 0;
  double last_dt_ = 0.0;
  double last_rho_ = -1.0;
  double constant_ = 0.0;
  int refused_T_ = 0;         // horizon of the last try_closed_form() refusal with a relaxed line in cf_v_ (0: none)
  double refused_dt_ = 0.0;   // its sample time
};

}  // namespace imacatch::qp
