#pragma once
// Closed-form optimum of one axis of the velocity-matching planner QP (axis_planner_qp.hpp) for the
// working sets that hold only acceleration rows and the terminal velocity row: the optimum is a
// clipped line of accelerations, found by a primal-dual iteration on two scalars, O(T) per step.
//
// Derivation. With accelerations a_i = v_i - v_{i-1} (v_{-1} = v_prev), the catch equality
// sum_i v_i = D = (x_o - x_0) / dt (multiplier lambda), the acceleration rows |a_i| <= delta =
// a_max dt (multipliers m_i^+, m_i^- >= 0) and the terminal velocity row |v_{T-1}| <= v_max
// (nu^+, nu^-), stationarity in v_i reads, with w_i = rho a_i + m_i^+ - m_i^-:
//   w_i - w_{i+1} = lambda                     (i <= T-2),
//   w_{T-1} + (v_{T-1} - v_o) + nu^+ - nu^- = lambda.
// So w is a line, w_i / rho = alpha - beta i (beta = lambda / rho), whichever acceleration rows
// are active; on a free sample a_i = alpha - beta i, and an active row's multiplier
// rho (alpha - beta i) - rho a_i has the right sign exactly when the line lies beyond the bound on
// that side. Hence a_i = clamp(alpha - beta i, -delta, delta): a line clipped at both ends (a line
// is monotone, so the clipped samples are a prefix and a suffix). With the clip pattern fixed
// (the first n1 samples at c1, the last n2 at c2, the free samples F between) the two remaining
// conditions are linear in (alpha, beta):
//   (1) sum_i v_i = T v_prev + sum_k (T - k) a_k = D;
//   (2a) free terminal:   rho (alpha - beta T) = v_o - v_{T-1};
//   (2b) pinned terminal: v_{T-1} = u = side * v_max (v_{T-1} = v_prev + sum_k a_k), with the row's
//        multiplier nu = side ((v_{T-1} - v_o) + rho (alpha - beta T)) >= 0 (side = +1 for the lower
//        bound -v_max, -1 for the upper bound).
// Without clipping, (1) + (2a) is the 2x2 system of the unconstrained optimum (the accelerations
// fall by beta per sample). The pattern is found by a damped semismooth Newton iteration on
// (alpha, beta): each step aims at the 2x2 solution for the pattern of the current line (the
// primal-dual active-set step) and is halved until the residual of (1), (2) falls, until the
// line solves its own pattern (at most kMaxPatternSteps 2x2 solves in all, halving at most five
// times per step). The terminal row is pinned when the
// free line's v_{T-1} leaves the box on that side and freed when its multiplier turns negative.
// When that does not settle, the bang-bang candidate (every sample clipped but the switch, the
// terminal row free: a tiny rho makes the line so steep that the halved steps do not reach it)
// is tried directly, O(T). The candidate satisfies stationarity and dual feasibility by construction; if
// it also meets every velocity and position row (exactly, no tolerance) and every acceleration
// row (a clipped sample to 1e-12 relative: the round-off of v_{i-1} + a_i) it satisfies
// the KKT conditions of the strictly convex QP and is its unique optimum. Otherwise (a position
// or a non-terminal velocity row would be active, the pattern does not settle, or no sample is
// free, or one with the terminal row pinned: a singular system) the function says so and the
// caller runs the active-set solvers.
// O(T) per pattern step, no allocation.
#include "imacatch/qp/axis_planner_problem.hpp"

#include <Eigen/Core>

namespace imacatch::qp {

struct AxisClosedForm {
  // +1: the terminal velocity row at its lower bound, -1 at its upper bound, 0: no row active.
  int terminal_side = 0;
  // The active acceleration rows: the first ramp_start samples (natural order) on start_side, the
  // last ramp_end samples on end_side (+1: a_i = -a_max dt, the lower bound; -1: the upper bound).
  int ramp_start = 0, start_side = 0, ramp_end = 0, end_side = 0;
  int pattern_steps = 0;  // 2x2 solves made (each O(T) with its pattern and residual checks)
  double cost = 0.0;      // the planner cost 1/2 (v_{T-1} - v_o)^2 + rho/2 sum a_i^2
  // On a refusal: true when the line settled on its pattern (the fields above describe it) but
  // violates a non-terminal velocity or a position row. That pattern is then the optimum's
  // working set of the problem without those rows: a warm start for the active-set solver, which
  // only has to add the violated rows and mend the ramps next to them.
  bool relaxed = false;
};

// The budget of 2x2 solves (a refusal costs at most this many O(T) passes, plus up to five halved
// steps each); 3-6 settle 95 % of the ramp problems of the tests.
inline constexpr int kMaxPatternSteps = 8;

// true: v.head(p.T) is the certified optimum and out describes it. false: no working set of
// acceleration rows and the terminal velocity row gives a KKT point (or T < 2, invalid data): v
// is left in an unspecified state, except after a refusal with out.relaxed (above): then v holds
// that relaxed line (the rows it violates included). clip = false: only the unclipped line (no acceleration row
// active): one or two 2x2 solves and one pass, so that a refusal costs next to nothing (the
// warm-started structured solver is then cheaper than the clipped iteration).
bool solve_axis_closed_form(const AxisPlannerProblem& p, Eigen::Ref<Eigen::VectorXd> v,
                            AxisClosedForm& out, bool clip = true) noexcept;

}  // namespace imacatch::qp
