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
// (4) A is rebuilt (and its row norms recomputed) only when T or dt changes. The solver is DenseQp
// (Goldfarb-Idnani) on the T-variable problem.
#include "imacatch/qp/dense_qp.hpp"

#include <Eigen/Core>

#include <limits>
#include <vector>

namespace imacatch::qp {

struct AxisPlannerProblem {
  int T = 0;             // T_p, planner samples until the catch (1 <= T <= capacity)
  double dt = 0.01;      // Delta t_p [s]
  double x0 = 0.0;       // x_r^i, current position
  double v_prev = 0.0;   // current velocity (v_{-1})
  double x_target = 0.0; // x_o^{t_c}
  double v_target = 0.0; // xdot_o^{t_c}
  double x_min = -std::numeric_limits<double>::infinity();
  double x_max = std::numeric_limits<double>::infinity();
  double v_max = std::numeric_limits<double>::infinity();
  double a_max = std::numeric_limits<double>::infinity();
  double rho = 1e-3;     // smoothing weight (> 0)
};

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

class AxisPlannerQp {
public:
  explicit AxisPlannerQp(int T_max = 100, const DenseQpSettings& settings = {});

  // Solves one axis. No allocation (a new rho re-factorises, O(T_max^3)). Returns invalid_input
  // for T outside [1, T_max], dt <= 0, rho <= 0, NaN; infeasible if the catch position cannot be
  // reached within the limits.
  Status solve(const AxisPlannerProblem& p) noexcept;

  Eigen::Ref<const Eigen::VectorXd> v() const { return v_.head(T_); }  // v_0..v_{T-1}
  const Info& info() const { return qp_.info(); }
  double cost() const { return qp_.info().objective + constant_; }
  int capacity() const { return T_max_; }
  void reset_warm_start() noexcept { qp_.reset_warm_start(); }

private:
  int T_max_;
  DenseQp qp_;
  Eigen::MatrixXd H_, A_;
  Eigen::VectorXd g_, lb_, ub_, bl_, bu_, v_;
  int last_T_ = -1;
  int T_ = 0;
  double last_dt_ = 0.0;
  double last_rho_ = -1.0;
  double constant_ = 0.0;
};

}  // namespace imacatch::qp
