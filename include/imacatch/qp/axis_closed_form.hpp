#pragma once
// Closed-form optimum of one axis of the velocity-matching planner QP (axis_planner_qp.hpp) for the
// two working sets that need no active-set iteration: no inequality row active, or only the
// terminal velocity row v_{T-1} = +-v_max (a falling ball faster than the planner's v_max).
//
// Derivation. With accelerations a_i = v_i - v_{i-1} (v_{-1} = v_prev) and the catch equality
// sum_i v_i = D = (x_o - x_0) / dt with multiplier lambda, stationarity in v_i for i <= T-2 is
// rho (a_i - a_{i+1}) = lambda: the acceleration falls by mu = lambda / rho per sample,
//   a_i = a_0 - i mu,   v_i = v_prev + (i+1) a_0 - mu i(i+1)/2,
//   sum_i v_i = T v_prev + a_0 T(T+1)/2 - mu (T-1)T(T+1)/6 = D.                    (1)
// The terminal sample closes the system:
//   free:   (v_{T-1} - v_o) + rho a_{T-1} = lambda
//           <=> (T + rho) a_0 - (T(T-1)/2 + rho T) mu = v_o - v_prev;              (2a)
//   pinned: v_{T-1} = u = side * v_max <=> T a_0 - mu T(T-1)/2 = u - v_prev,        (2b)
//           with the row's multiplier nu = side * ((u - v_o) + rho (a_{T-1} - mu)) >= 0
//           (side = +1 for the lower bound -v_max, -1 for the upper bound). Pinning is tried only
//           when the free candidate's v_{T-1} leaves the box on that side, which implies nu >= 0
//           for a single active row (strict convexity); the sign is still checked (round-off).
// (1) with (2a) or (2b) is a 2x2 system in (a_0, mu), nonsingular for T >= 2. The candidate
// satisfies stationarity and dual feasibility by construction; if it also meets every velocity,
// acceleration and position row (exactly, no tolerance) it satisfies the KKT conditions of the
// strictly convex QP and is its unique optimum. Otherwise the function says so and the caller
// runs the active-set solvers. O(T), no allocation.
#include "imacatch/qp/axis_planner_problem.hpp"

#include <Eigen/Core>

namespace imacatch::qp {

struct AxisClosedForm {
  // +1: the terminal velocity row at its lower bound, -1 at its upper bound, 0: no row active.
  int terminal_side = 0;
  double cost = 0.0;  // the planner cost 1/2 (v_{T-1} - v_o)^2 + rho/2 sum a_i^2
};

// true: v.head(p.T) is the certified optimum and out describes it. false: neither working set
// gives a KKT point (or T < 2, invalid data): v is left in an unspecified state.
bool solve_axis_closed_form(const AxisPlannerProblem& p, Eigen::Ref<Eigen::VectorXd> v,
                            AxisClosedForm& out) noexcept;

}  // namespace imacatch::qp
