// Velocity-matching planner (eq:general_QP_formulation); see velocity_matching_planner.hpp.
#include "imacatch/planning/velocity_matching_planner.hpp"

#include "imacatch/planning/kinematic_bound.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace imacatch::planning {

namespace {
// A feasible velocity sequence with the best reachable terminal velocity u (clamp of v_o to the
// reachable range): the convex combination of the lower and upper envelopes at u
// (kinematic_bound.hpp) that meets the displacement. false if there is none, or (only_unique) if
// it is not the only feasible sequence ending at u (v_o within reach, or u on the velocity box
// with displacement to spare) or it leaves the position box: then the optimum's working set is
// not the envelope's. When it is the only one (u at a reachable bound set by the displacement)
// and inside the box, the optimum's working set is the envelope's unless the terminal mismatch is
// of the order of rho's pull; a warm re-plan then starts from it.
bool envelope_guess(const qp::AxisPlannerProblem& p, Eigen::VectorXd& v, bool only_unique = false,
                    bool only_in_box = false) {
  if (!std::isfinite(p.v_max) || !std::isfinite(p.a_max)) return false;
  const double d = p.x_target - p.x0;
  const TerminalVelocityRange r =
      reachable_terminal_velocity(p.T, p.dt, p.v_prev, d, p.v_max, p.a_max);
  if (!r.feasible) return false;
  const double box_margin = 1e-9 * p.v_max;
  const bool unique_hi = p.v_target > r.hi && r.hi < p.v_max - box_margin;
  const bool unique_lo = p.v_target < r.lo && r.lo > -p.v_max + box_margin;
  if (only_unique && !unique_hi && !unique_lo) return false;
  const double u = std::clamp(p.v_target, r.lo, r.hi);
  const double delta = p.a_max * p.dt;
  double s_lo = 0.0, s_hi = 0.0;
  for (int i = 0; i < p.T; ++i) {
    const double back = (p.T - 1 - i) * delta;
    s_lo += std::max({-p.v_max, p.v_prev - (i + 1) * delta, u - back});
    s_hi += std::min({p.v_max, p.v_prev + (i + 1) * delta, u + back});
  }
  const double S = d / p.dt;
  const double w = s_hi > s_lo ? std::clamp((s_hi - S) / (s_hi - s_lo), 0.0, 1.0) : 0.0;
  for (int i = 0; i < p.T; ++i) {
    const double back = (p.T - 1 - i) * delta;
    const double lo = std::max({-p.v_max, p.v_prev - (i + 1) * delta, u - back});
    const double hi = std::min({p.v_max, p.v_prev + (i + 1) * delta, u + back});
    v[i] = w * lo + (1.0 - w) * hi;
  }
  if (!only_unique && !only_in_box) return true;
  // The envelope ignores the position box: outside it, it is not the optimum's working set.
  double x = p.x0;
  for (int i = 0; i + 1 < p.T; ++i) {
    x += p.dt * v[i];
    if (x < p.x_min || x > p.x_max) return false;
  }
  return true;
}

// A first plan whose terminal velocity points away from a position-box side that the target is
// near: the fastest climb from rest at that side (n samples, the first increment partial, the
// rest at a_max) bounds the terminal velocity below both v_o and the box-free reachable range, so
// the optimum rests on the box (two position rows) and then climbs (n - 1 acceleration rows).
// The guess: a smooth descent (cubic Hermite in position, no row active) from (x_0, v_prev) to
// the box side at rest, one sample at rest, the climb. false if that structure does not apply.
// (Without it such an axis walks the touch point along the box one Goldfarb-Idnani step at a
// time: 17-24 working-set changes on the thrower's first plans.)
bool box_climb_guess(const qp::AxisPlannerProblem& p, Eigen::VectorXd& v) {
  if (!std::isfinite(p.v_max) || !std::isfinite(p.a_max) || p.T < 4) return false;
  for (const double s : {1.0, -1.0}) {  // the lower side, then the upper side mirrored
    const double x0 = s * p.x0, vp = s * p.v_prev, xt = s * p.x_target, vt = s * p.v_target;
    const double side = s > 0.0 ? p.x_min : -p.x_max;
    if (!std::isfinite(side) || !(vt > 0.0) || !(x0 > side)) continue;
    const double D = (xt - side) / p.dt;  // the climb's displacement in velocity x samples
    const double delta = p.a_max * p.dt;
    if (!(D > 0.0) || D > 0.5 * p.T * (p.T + 1) * delta) continue;
    int n = 1;
    while (0.5 * n * (n + 1) * delta < D) ++n;  // n full steps reach D, n - 1 do not
    const double first = (D - 0.5 * n * (n - 1) * delta) / n;
    const double u = first + (n - 1) * delta;  // the climb's terminal velocity
    const int m = p.T - n - 1;                 // descent samples
    if (!(u < p.v_max) || !(u < vt) || m < 2) continue;
    const TerminalVelocityRange r = reachable_terminal_velocity(p.T, p.dt, vp, xt - x0, p.v_max, p.a_max);
    if (!r.feasible || !(u < r.hi)) continue;  // the box is not what bounds the terminal velocity
    const double tau = m * p.dt;
    double prev = x0;
    for (int i = 0; i < m; ++i) {
      const double h = (i + 1) / static_cast<double>(m), h2 = h * h, h3 = h2 * h;
      const double x = i + 1 == m ? side
                                  : (2 * h3 - 3 * h2 + 1) * x0 + (h3 - 2 * h2 + h) * tau * vp + (3 * h2 - 2 * h3) * side;
      v[i] = s * (x - prev) / p.dt;
      prev = x;
    }
    v[m] = 0.0;
    for (int k = 0; k < n; ++k) v[m + 1 + k] = s * (first + k * delta);
    return true;
  }
  return false;
}

// One transition onto a velocity plateau at rate b (plateau_guess below): increments
// inc[k] = min(delta, b (t - k)), k = 0 .. n - 1, n = ceil(t), with the line's zero t (real)
// chosen so that they cover c exactly; t, and with it the profile, is continuous in b. Returns n
// (0 if c <= 0; -1 if n would exceed n_max).
int transition(double c, double b, double delta, int n_max, double* inc) {
  if (!(c > 0.0)) return 0;
  int n = 0;
  for (double sum = 0.0; sum < c;) {
    if (++n > n_max) return -1;
    sum += std::min(delta, b * n);
  }
  // On (n - 1, n] the first N_c samples are clipped (t - k >= delta / b), the others follow the
  // line: C(t) = N_c delta + b ((n - N_c) t - sum_{k = N_c}^{n - 1} k) = c, linear in t.
  const double r = delta / b;
  int nc = std::clamp(static_cast<int>(std::floor(n - r)) + 1, 0, n - 1);
  double t = n;
  for (int pass = 0; pass < n; ++pass) {
    t = (c - nc * delta) / (b * (n - nc)) + 0.5 * (nc + n - 1);
    const int at = std::clamp(static_cast<int>(std::floor(t - r)) + 1, 0, n - 1);
    if (at >= nc) break;
    nc = at;
  }
  for (int k = 0; k < n; ++k) inc[k] = std::min(delta, b * (t - k));
  return n;
}

// A first plan whose optimum runs on a velocity plateau at `level` (+-v_max; the closed form's
// relaxed line cuts the velocity box on that side only). Stationarity makes the accelerations one
// line alpha - beta i on every run of free samples (axis_closed_form.hpp), so the transition onto
// the plateau (from v_prev) and the one off it (to u: v_o inside the box, else its side) fall at
// one common rate b, clipped at a_max dt, reaching zero at the plateau (transition above). The
// plateau lengthens as b grows; b comes from bisection so that the sequence meets the
// displacement. The guess: the clipped samples and the plateau. false if no rate leaves a plateau
// and meets the displacement, or the sequence leaves the position box. inc: T scratch doubles.
bool plateau_guess(const qp::AxisPlannerProblem& p, double level, Eigen::VectorXd& v, Eigen::VectorXd& inc) {
  if (!std::isfinite(p.v_max) || !std::isfinite(p.a_max) || p.T < 4 || !(p.a_max > 0.0)) return false;
  const double side = level > 0.0 ? 1.0 : -1.0, delta = p.a_max * p.dt;
  const double u = std::clamp(p.v_target, -p.v_max, p.v_max);
  const double c1 = side * (level - p.v_prev), c2 = side * (level - u);
  if (!(c1 >= 0.0) || !(c2 >= 0.0)) return false;
  // The sequence for rate b (written to v if `write`); its sum of velocities, or NaN without a
  // plateau sample. The plateau's part of the sum is closed-form, so a step costs the ramps only.
  auto build = [&](double b, bool write) {
    const int n1 = transition(c1, b, delta, p.T, inc.data());
    if (n1 < 0) return std::numeric_limits<double>::quiet_NaN();
    double x = p.v_prev, sum = 0.0;
    for (int k = 0; k < n1; ++k) {
      x += side * inc[k];
      sum += x;
      if (write) v[k] = x;
    }
    const int n2 = transition(c2, b, delta, p.T - n1 - 1, inc.data());
    if (n2 < 0) return std::numeric_limits<double>::quiet_NaN();
    sum += level * (p.T - n1 - n2);
    if (write) v.segment(n1, p.T - n1 - n2).setConstant(level);
    x = u;
    for (int m = 0; m < n2; ++m) {  // backwards from u at the last sample
      sum += x;
      if (write) v[p.T - 1 - m] = x;
      x += side * inc[m];
    }
    return sum;
  };
  const double D = (p.x_target - p.x0) / p.dt;
  if (!(side * build(delta, false) >= side * D)) return false;  // the longest plateau falls short (or none)
  double lo = 0.0, hi = delta;                               // side * S(b) rises with b
  for (int it = 0; it < 16; ++it) {
    const double b = 0.5 * (lo + hi), S = build(b, false);
    if (std::isnan(S) || side * S < side * D) {
      lo = b;
    } else {
      hi = b;
    }
  }
  if (std::isnan(build(hi, true))) return false;
  double x = p.x0;
  for (int i = 0; i + 1 < p.T; ++i) {
    x += p.dt * v[i];
    if (x < p.x_min || x > p.x_max) return false;
  }
  return true;
}

std::array<qp::AxisPlannerQp, 6> make_qps(const PlannerConfig& c) {
  c.validate();
  return {qp::AxisPlannerQp(c.T_max), qp::AxisPlannerQp(c.T_max), qp::AxisPlannerQp(c.T_max),
          qp::AxisPlannerQp(c.T_max), qp::AxisPlannerQp(c.T_max), qp::AxisPlannerQp(c.T_max)};
}
}  // namespace

// The warm start of an axis's first plan (no working set yet), after try_closed_form(p, clip)
// refused: the guesses in the order of how closely they are known to hold. (1) The envelope when
// it is the only feasible sequence ending at the best reachable velocity: then it is the optimum.
// (2) The descent, rest and climb at a box side (box_climb_guess). (3) When the closed form's
// line settled on its clip pattern but cuts the velocity box on one side: the plateau there with
// one ramp rate onto and off it (plateau_guess), else (4) that line clipped to the velocity box
// (the optimum's working set but for the rows it cuts and the ramps next to them). (5) Any
// envelope in the box, an arbitrary feasible sequence. (6) Cold, from the unconstrained optimum.
// Measured (the 64 throws of BM_VmPlannerSolve_Throw3DConfigFacing, each tick the fastest of 30
// replays): thrower flight 7's y axis (a reversal: 0.23 m back, +1.03 m/s, v_max 1 m/s, the
// velocity box cut in mid-course) took 9 working-set solves and 33 us from (5), 2 and 14 us from
// (4), 1 from (3); at throw-3d.yaml's caps (0.589 m/s) 20 solves from (4), 1 from (3).
void VelocityMatchingPlanner::first_plan_warm_start(int a) noexcept {
  const qp::AxisPlannerProblem& p = problems_[a];
  auto guessed = [&] { qps_[a].guess_working_set(p, guess_.head(p.T)); };
  if (envelope_guess(p, guess_, /*only_unique=*/true, /*only_in_box=*/true)) return guessed();
  if (box_climb_guess(p, guess_)) return guessed();
  const int cut = qps_[a].relaxed_box_side(p);
  if (cut != 0 && plateau_guess(p, cut * p.v_max, guess_, scratch_)) return guessed();
  if (qps_[a].guess_relaxed_working_set(p)) return;
  if (envelope_guess(p, guess_, /*only_unique=*/false, /*only_in_box=*/true)) return guessed();
  qps_[a].reset_warm_start();  // cold: from the unconstrained optimum, sweeps first
}

VelocityMatchingPlanner::VelocityMatchingPlanner(const PlannerConfig& config)
    : cfg_(config), qps_(make_qps(config)) {
  plan_.v.setZero(6, cfg_.T_max);
  guess_.setZero(cfg_.T_max);
  scratch_.setZero(cfg_.T_max);
  // Factorise H for rho now (O(T_max^3)), not in the first real-time plan().
  qp::AxisPlannerProblem warm;
  warm.T = 1;
  warm.x_target = 0.01;
  warm.rho = cfg_.rho;
  for (auto& q : qps_) {
    q.solve(warm);
    q.reset_warm_start();
  }
}

void VelocityMatchingPlanner::reset() noexcept {
  has_plan_ = false;
  for (auto& q : qps_) q.reset_warm_start();
}

PlanStatus VelocityMatchingPlanner::hold(const ReferenceState& now) noexcept {
  make_braking_plan(now, cfg_, plan_);
  has_plan_ = false;  // a hold never freezes the next plan
  solved_ = false;
  return PlanStatus::hold;
}

PlanStatus VelocityMatchingPlanner::plan(const ReferenceState& now, const CatchTarget& target) noexcept {
  solved_ = false;
  const double tau = target.t_c - now.t;
  if (!std::isfinite(tau) || !target.position.allFinite() || !target.velocity.allFinite() ||
      !now.x.allFinite() || !now.v.allFinite()) {
    return hold(now);
  }
  if (has_plan_ && tau < cfg_.t_freeze && plan_.t_end() > now.t) return PlanStatus::frozen;
  if (tau <= 0.0) return hold(now);
  int T = static_cast<int>(std::ceil(tau / cfg_.dt_p - 1e-9));
  T = std::clamp(T, 1, cfg_.T_max);
  const double dt = tau / T;
  const PlannerLimits& L = cfg_.limits;
  PlanStatus status = PlanStatus::catch_plan;
  solve_time_s_ = 0.0;
  for (int a = 0; a < 6; ++a) {
    qp::AxisPlannerProblem& p = problems_[a];
    p.T = T;
    p.dt = dt;
    p.x0 = now.x(a);
    p.v_prev = now.v(a);
    p.x_target = a < 3 ? target.position(a) : orientation_goal(target, cfg_, a - 3);
    p.v_target = a < 3 ? target.velocity(a) : 0.0;
    p.x_min = L.x_min(a);
    p.x_max = L.x_max(a);
    p.v_max = L.v_max(a);
    p.a_max = L.a_max(a);
    p.rho = cfg_.rho;
    AxisOutcome& o = outcomes_[a];
    o = AxisOutcome{};
    if (p.x0 == p.x_target && p.v_prev == 0.0 && p.v_target == 0.0 && p.x_min <= p.x0 &&
        p.x0 <= p.x_max) {
      // At rest on its target (e.g. x, y and the orientation in the drop): v = 0 has cost 0,
      // the unique optimum; no QP needed.
      plan_.v.row(a).head(T).setZero();
      o.status = qp::Status::optimal;
      continue;
    }
    // Every feasible sequence moves within [d_lo, d_hi] (closed form) and ends inside the
    // position box (its last row is the catch position): a target clearly outside either is
    // infeasible, so its QP (which would only say so, at the cost of a failed solve) is skipped
    // and the nearest feasible target is solved at once.
    double d_lo = 0.0, d_hi = 0.0;
    reachable_displacement(T, dt, p.v_prev, p.v_max, p.a_max, d_lo, d_hi);
    const double d = p.x_target - p.x0;
    const double slack = 1e-7 * std::max(1.0, std::abs(d));
    const double box_slack = 1e-7 * std::max(1.0, std::abs(p.x_target));
    // No sequence from the current state stays in the box (kinematic_bound.hpp): no target is
    // feasible, so neither the QP nor the nearest-feasible target is tried (each would only fail,
    // at the cost of a full solve and a dense fallback).
    const double lowest = lowest_rising_position(T, dt, p.x0, p.v_prev, p.v_max, p.a_max);
    const double highest = -lowest_rising_position(T, dt, -p.x0, -p.v_prev, p.v_max, p.a_max);
    const bool stop_outside = lowest < p.x_min - 1e-7 * std::max(1.0, std::abs(p.x_min)) ||
                              highest > p.x_max + 1e-7 * std::max(1.0, std::abs(p.x_max));
    if (stop_outside || d < d_lo - slack || d > d_hi + slack || p.x_target < p.x_min - box_slack ||
        p.x_target > p.x_max + box_slack) {
      o.status = qp::Status::infeasible;
    } else {
      // A first plan tries the clipped line (ramps at full acceleration), a re-plan only the
      // unclipped one: its structured solver is warm (working set and factor from the last tick),
      // and a clipped attempt that fails, or one that succeeds and leaves the factor cold, would
      // cost more than the warm solve.
      if (qps_[a].try_closed_form(p, /*clip=*/!has_plan_)) {
        o.status = qp::Status::optimal;
      } else {
        if (has_plan_) {
          // A re-plan keeps the last tick's working set unless the envelope is the only choice.
          if (envelope_guess(p, guess_, /*only_unique=*/true, /*only_in_box=*/true)) {
            qps_[a].guess_working_set(p, guess_.head(T));
          }
        } else {
          first_plan_warm_start(a);
        }
        o.status = qps_[a].solve(p, /*closed_form=*/false);
      }
      solve_time_s_ += qps_[a].info().solve_time_s;
    }
    if (o.status != qp::Status::optimal && !stop_outside) {
      // Nearest feasible terminal point: inside the reachable displacement and the box.
      const double lo = std::max(p.x0 + d_lo, p.x_min), hi = std::min(p.x0 + d_hi, p.x_max);
      const double margin = 1e-6 + 1e-3 * std::max(hi - lo, 0.0);
      if (lo + margin <= hi - margin) {
        p.x_target = std::clamp(p.x_target, lo + margin, hi - margin);
        o.clamped = true;
        if (envelope_guess(p, guess_)) qps_[a].guess_working_set(p, guess_.head(T));
        o.status = qps_[a].solve(p);
        solve_time_s_ += qps_[a].info().solve_time_s;
      }
    }
    if (o.status == qp::Status::optimal) {
      plan_.v.row(a).head(T) = qps_[a].v().transpose();
      if (o.clamped) status = PlanStatus::nearest_feasible;
    } else {
      o.braking = true;
      const double dv = p.a_max * dt;
      for (int i = 0; i < T; ++i) {
        const double m = std::max(std::abs(p.v_prev) - (i + 1) * dv, 0.0);
        plan_.v(a, i) = std::copysign(m, p.v_prev);
      }
      status = PlanStatus::infeasible;
    }
  }
  plan_.T = T;
  plan_.t0 = now.t;
  plan_.dt = dt;
  plan_.x0 = now.x;
  plan_.v0 = now.v;
  has_plan_ = status != PlanStatus::infeasible;
  solved_ = true;
  return status;
}

}  // namespace imacatch::planning
