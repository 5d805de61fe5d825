#pragma once
// Closed-form kinematic bound of one planner axis (no position box): the terminal velocities
// v_{T-1} reachable by a sequence v_0..v_{T-1} with |v_i| <= v_max, |v_i - v_{i-1}| <= a_max dt
// (v_{-1} = v0) and dt sum v_i = d (eq:general_QP_formulation's constraints).
//
// Derivation. For a fixed terminal value u, the pointwise lower envelope
//   l_i(u) = max(-v_max, v0 - (i+1) delta, u - (T-1-i) delta),   delta = a_max dt,
// and the upper envelope (min of the mirrored terms) are themselves feasible sequences, and every
// feasible sequence with v_{T-1} = u lies between them. So u is reachable iff
//   S_min(u) = sum_i l_i(u) <= d/dt <= S_max(u).
// S_min, S_max are non-decreasing and piecewise linear in u; the breakpoints
// b_i = max(-v_max, v0 - (i+1) delta) + (T-1-i) delta decrease with i, so on each piece the terms
// i >= k take the value u - (T-1-i) delta and S_min(u) = sum_{i<k} L_i + (T-k) u - sum_{i>=k} c_i:
// the largest reachable u solves one linear equation on the right piece (and the smallest, by
// symmetry v -> -v). The best velocity match is clamp(v_target, u_lo, u_hi): its error is the
// kinematic bound.
//
// Continuous-time check (v0 = 0, descending to d < 0, enough time): u_lo = -min(v_max,
// sqrt(2 a_max |d|)) as dt -> 0.
namespace imacatch::planning {

struct TerminalVelocityRange {
  bool feasible = false;  // some sequence reaches d at all
  double lo = 0.0, hi = 0.0;
};

TerminalVelocityRange reachable_terminal_velocity(int T, double dt, double v0, double d,
                                                  double v_max, double a_max) noexcept;

// clamp(v_target, lo, hi); NaN when infeasible.
double best_terminal_velocity(int T, double dt, double v0, double d, double v_max, double a_max,
                              double v_target) noexcept;

// Reachable displacement interval [d_lo, d_hi] in T samples (no terminal condition).
void reachable_displacement(int T, double dt, double v0, double v_max, double a_max, double& d_lo,
                            double& d_hi) noexcept;

// The lowest point, over the positions that the position box constrains (after samples
// 0..T-2; the last one is the catch), of the sequence that accelerates upwards at a_max from v0
// (v_i = min(v_max, v0 + (i+1) a_max dt)). Every sequence within the acceleration limit is at
// least as low after each sample, so no sequence stays above a bound x_min higher than this: the
// problem is infeasible whatever the target. Moving down, it is the fastest stop's point; at
// rest or moving up, the position after the first sample (x0 itself is not constrained: a state
// just below the box may return into it). The mirror, -lowest_rising_position(T, dt, -x0, -v0,
// ...), bounds x_max. x0 when T < 2 (no constrained position).
double lowest_rising_position(int T, double dt, double x0, double v0, double v_max, double a_max) noexcept;

}  // namespace imacatch::planning
