#pragma once
// The data of one axis of the velocity-matching planner QP (paper eq:general_QP_formulation);
// see axis_planner_qp.hpp for the problem statement and its solvers.
#include <limits>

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

}  // namespace imacatch::qp
