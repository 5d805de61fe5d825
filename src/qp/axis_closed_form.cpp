// Closed-form optimum of one planner axis; derivation in axis_closed_form.hpp.
#include "imacatch/qp/axis_closed_form.hpp"

#include "imacatch/qp/status.hpp"

#include <algorithm>
#include <cmath>

namespace imacatch::qp {
namespace {

bool bounded(double v) { return std::isfinite(v) && std::abs(v) < kInfinity; }

bool valid(const AxisPlannerProblem& p, Eigen::Index capacity) {
  const double vals[] = {p.dt, p.x0, p.v_prev, p.x_target, p.v_target, p.rho};
  for (double v : vals) {
    if (!std::isfinite(v)) return false;
  }
  if (std::isnan(p.x_min) || std::isnan(p.x_max) || std::isnan(p.v_max) || std::isnan(p.a_max)) {
    return false;
  }
  return p.T >= 2 && p.T <= capacity && p.dt > 0.0 && p.rho > 0.0 && p.v_max > 0.0 &&
         p.a_max > 0.0 && p.x_min <= p.x_target && p.x_target <= p.x_max;
}

// The clip pattern: samples k < n1 at c1, k >= T - n2 at c2, the others free (a_k = alpha - beta k).
struct Clip {
  int n1 = 0, n2 = 0;
  double c1 = 0.0, c2 = 0.0;
  bool operator==(const Clip& o) const { return n1 == o.n1 && n2 == o.n2 && c1 == o.c1 && c2 == o.c2; }
};

// The sums of a pattern over its samples, in closed form: with them the two conditions are
// sum_k (T - k) a_k = weighted + alpha s0 - beta s1 and sum_k a_k = clipped + alpha n - beta sk.
struct PatternSums {
  double n = 0.0, sk = 0.0, s0 = 0.0, s1 = 0.0;  // over the free samples: count, sum k, sum (T-k), sum (T-k) k
  double clipped = 0.0, weighted = 0.0;         // sum c, sum (T - k) c over the clipped samples
};

PatternSums sums_of(const AxisPlannerProblem& p, const Clip& c) {
  const double T = p.T, a = c.n1, b = p.T - c.n2;  // free samples k in [a, b)
  auto squares = [](double m) { return (m - 1.0) * m * (2.0 * m - 1.0) / 6.0; };  // sum_{k<m} k^2
  PatternSums s;
  s.n = b - a;
  s.sk = (a + b - 1.0) * s.n / 2.0;
  s.s0 = T * s.n - s.sk;
  s.s1 = T * s.sk - (squares(b) - squares(a));
  s.clipped = c.c1 * a + c.c2 * c.n2;
  s.weighted = c.c1 * (T * a - a * (a - 1.0) / 2.0) + c.c2 * (c.n2 * (c.n2 + 1.0) / 2.0);
  return s;
}

// (1) and (2a) (side = 0) or (2b) (side = +-1, u = -side v_max) for a pattern, as a 2x2 linear
// system in the line: c11 alpha - c12 beta = r1, c21 alpha - c22 beta = r2.
struct LineSystem {
  double c11 = 0.0, c12 = 0.0, r1 = 0.0, c21 = 0.0, c22 = 0.0, r2 = 0.0;
  double n = 0.0;  // the pattern's free samples
};

LineSystem line_system(const AxisPlannerProblem& p, int side, const Clip& c) {
  const PatternSums s = sums_of(p, c);
  LineSystem L;
  L.n = s.n;
  // (1): alpha s0 - beta s1 = D - T v_prev - weighted.
  L.c11 = s.s0;
  L.c12 = s.s1;
  L.r1 = (p.x_target - p.x0) / p.dt - p.T * p.v_prev - s.weighted;
  // (2a): alpha (rho + n) - beta (rho T + sk) = v_o - v_prev - clipped;
  // (2b): alpha n - beta sk = u - v_prev - clipped.
  L.c21 = s.n;
  L.c22 = s.sk;
  L.r2 = -side * p.v_max - p.v_prev - s.clipped;
  if (side == 0) {
    L.c21 += p.rho;
    L.c22 += p.rho * p.T;
    L.r2 = p.v_target - p.v_prev - s.clipped;
  }
  return L;
}

// (alpha, beta) solving the pattern's system.
bool line_coefficients(const AxisPlannerProblem& p, int side, const Clip& c, double& alpha, double& beta) {
  const LineSystem L = line_system(p, side, c);
  if (L.n < 1.0) return false;  // (1) would have no unknown (one free sample suffices for (2a))
  const double det = -L.c11 * L.c22 + L.c12 * L.c21;
  if (!(std::abs(det) > 0.0)) return false;
  alpha = (-L.r1 * L.c22 + L.c12 * L.r2) / det;
  beta = (L.c11 * L.r2 - L.c21 * L.r1) / det;
  return std::isfinite(alpha) && std::isfinite(beta);
}

// The pattern of clamp(alpha - beta k, -delta, delta) in O(1): a line crosses each bound at most
// once, so the clipped samples are a prefix and a suffix; their lengths come from the crossing
// points, corrected by a direct test at the boundary (round-off at a tie).
bool clip_of(const AxisPlannerProblem& p, double alpha, double beta, Clip& c) {
  const double delta = p.dt * p.a_max;
  const int T = p.T;
  auto state = [&](int k) {
    const double w = alpha - beta * k;
    return w > delta ? delta : w < -delta ? -delta : 0.0;
  };
  c = Clip{};
  if (!std::isfinite(alpha) || !std::isfinite(beta)) return false;
  // Samples k with state(k) == s0 from the start (s0 = state(0) != 0): the bound is left where
  // alpha - beta k crosses +-delta.
  auto run = [&](int from, int step, double s) {
    if (s == 0.0) return 0;
    const double w0 = alpha - beta * from, slope = -beta * step;  // w at from + step m
    // state stays s while s w > delta, i.e. m < (s w0 - delta) / (-s slope) when s slope < 0.
    int m = T;
    if (s * slope < 0.0) {
      const double x = (s * w0 - delta) / (-s * slope);
      m = x >= T ? T : static_cast<int>(std::ceil(x));
    }
    m = std::clamp(m, 1, T);
    while (m > 1 && state(from + step * (m - 1)) != s) --m;
    while (m < T && state(from + step * m) == s) ++m;
    return m;
  };
  c.c1 = state(0);
  c.n1 = run(0, 1, c.c1);
  if (c.n1 < T) {
    c.c2 = state(T - 1);
    // (a line clipped on the same side at both ends is clipped throughout: no suffix)
    c.n2 = c.c2 != 0.0 && c.c2 != c.c1 ? run(T - 1, -1, c.c2) : 0;
  }
  if (c.n1 == 0) c.c1 = 0.0;
  if (c.n2 == 0) c.c2 = 0.0;
  return c.n1 + c.n2 <= T && (c.n1 + c.n2 == T || (state(c.n1) == 0.0 && state(T - 1 - c.n2) == 0.0));
}

double terminal_velocity(const AxisPlannerProblem& p, const Clip& c, double alpha, double beta) {
  const PatternSums s = sums_of(p, c);
  return p.v_prev + s.clipped + alpha * s.n - beta * s.sk;
}

// The terminal velocity row's side for the next step: a free v_{T-1} beyond the box pins it on
// that side; a pinned row whose multiplier nu (axis_closed_form.hpp, (2b)) is negative is freed.
int next_terminal_side(const AxisPlannerProblem& p, int side, double v_end, double alpha, double beta) {
  if (!bounded(p.v_max)) return 0;
  if (side == 0) return v_end > p.v_max ? -1 : v_end < -p.v_max ? 1 : 0;
  const double nu = side * ((-side * p.v_max - p.v_target) + p.rho * (alpha - beta * p.T));
  return nu < 0.0 ? 0 : side;
}

// The residual of (1) and (2a)/(2b) at a line, clipped (|r_1| / T + |r_2|, velocity units): the
// merit of the damped steps below; c is the line's pattern.
double residual(const AxisPlannerProblem& p, int side, const Clip& c, double alpha, double beta) {
  const LineSystem L = line_system(p, side, c);
  return std::abs(L.c11 * alpha - L.c12 * beta - L.r1) / p.T + std::abs(L.c21 * alpha - L.c22 * beta - L.r2);
}

// The clipped line for a fixed terminal side by a damped semismooth Newton iteration, from the
// unclipped line. A step goes to the solution of the 2x2 system for the clip pattern at the
// current line (the primal-dual active-set step); when that solution has another pattern, the
// step is halved until the residual falls (a full step can overshoot: it clips a whole ramp at
// once and the remaining free samples then ask for still more). Converged when the line solves
// its own pattern's system. clip = false: refuses any clipping.
bool settle_line(const AxisPlannerProblem& p, bool clip, int side, double& alpha, double& beta, Clip& c,
                 int& steps) {
  c = Clip{};
  ++steps;
  if (!line_coefficients(p, side, c, alpha, beta)) return false;
  while (steps < kMaxPatternSteps) {
    if (!clip_of(p, alpha, beta, c)) return false;
    if (!clip && (c.n1 > 0 || c.n2 > 0)) return false;
    double a_new = 0.0, b_new = 0.0;
    ++steps;
    if (!line_coefficients(p, side, c, a_new, b_new)) return false;
    Clip next;
    if (!clip_of(p, a_new, b_new, next)) return false;
    if (next == c) {
      alpha = a_new;
      beta = b_new;
      return true;
    }
    // Halve the step until the residual falls at a line that keeps enough free samples for the
    // next 2x2 system (one with the terminal row free, two pinned).
    const double r0 = residual(p, side, c, alpha, beta);
    const int min_free = side == 0 ? 1 : 2;
    auto acceptable = [&](double t) {
      const double a = alpha + t * (a_new - alpha), b = beta + t * (b_new - beta);
      Clip at;
      return clip_of(p, a, b, at) && p.T - at.n1 - at.n2 >= min_free &&
             residual(p, side, at, a, b) < (1.0 - 1e-4 * t) * r0;
    };
    double t = 1.0;
    while (t > 0.03 && !acceptable(t)) t *= 0.5;
    if (!(t > 0.03)) return false;
    alpha += t * (a_new - alpha);
    beta += t * (b_new - beta);
  }
  return false;
}

// The terminal row's side, then the line: the side from the unclipped free line (pinned where its
// v_{T-1} leaves the box, as without clipping), the line for it, and the side again from that
// line (pinned if its free v_{T-1} leaves the box, freed if the pinned row's multiplier is
// negative), at most twice more.
bool settle(const AxisPlannerProblem& p, bool clip, int& side, double& alpha, double& beta, Clip& c,
            int& steps) {
  c = Clip{};
  ++steps;
  if (!line_coefficients(p, 0, c, alpha, beta)) return false;
  side = next_terminal_side(p, 0, terminal_velocity(p, c, alpha, beta), alpha, beta);
  for (int attempt = 0; attempt < 3; ++attempt) {
    if (!settle_line(p, clip, side, alpha, beta, c, steps)) return false;
    const int next = next_terminal_side(p, side, terminal_velocity(p, c, alpha, beta), alpha, beta);
    if (next == side) return true;
    side = next;
  }
  return false;
}

// The bang-bang candidate: every sample clipped but one, k (the first k at c1, the rest at
// c2 = -c1), the terminal row free. (1) fixes a_k in O(1) per k; the one k with |a_k| <= delta
// is the switch. Then a_k = alpha - beta k and (2a) rho (alpha - beta T) = v_o - v_{T-1} give
// the line, which must clip the other samples on their sides. For a tiny rho the line is steep
// (|beta| of order (v_o - v_{T-1}) / (rho T)), which the Newton iteration above reaches only
// after many halved steps.
bool bang_bang(const AxisPlannerProblem& p, double& alpha, double& beta, Clip& c) {
  const double delta = p.dt * p.a_max;
  for (const double c1 : {delta, -delta}) {
    for (int k = 0; k < p.T; ++k) {
      c = Clip{k, p.T - 1 - k, k > 0 ? c1 : 0.0, k < p.T - 1 ? -c1 : 0.0};
      const PatternSums s = sums_of(p, c);
      const double ak = line_system(p, 0, c).r1 / (p.T - k);  // (1) with the one free a_k
      if (!(std::abs(ak) <= delta)) continue;
      const double v_end = p.v_prev + s.clipped + ak;
      if (bounded(p.v_max) && std::abs(v_end) > p.v_max) break;  // would need the pinned row
      beta = (ak - (p.v_target - v_end) / p.rho) / (p.T - k);
      alpha = ak + beta * k;
      Clip at;
      if (clip_of(p, alpha, beta, at) && at == c) return true;
      break;  // a_k is monotone in k: no other switch on this side
    }
  }
  return false;
}

// One pass over the samples (the terminal sample exactly on its bound when pinned): v and the
// planner cost; false if the line violates an inequality row (exact, no tolerance; the pinned
// terminal velocity row excluded). v is written in full either way.
bool evaluate(const AxisPlannerProblem& p, int side, const Clip& c, double alpha, double beta,
              Eigen::Ref<Eigen::VectorXd> v, double& cost) {
  const double x_lo = bounded(p.x_min) ? p.x_min : -kInfinity;
  const double x_up = bounded(p.x_max) ? p.x_max : kInfinity;
  const double v_lim = bounded(p.v_max) ? p.v_max : kInfinity;
  const double dv = bounded(p.a_max) ? p.dt * p.a_max : kInfinity;
  const int T = p.T;
  double prev = p.v_prev, x = p.x0, acc2 = 0.0;
  bool ok = true;
  for (int i = 0; i < T; ++i) {
    const bool last = i + 1 == T;
    const double ai = i < c.n1 ? c.c1 : i >= T - c.n2 ? c.c2 : alpha - beta * i;
    const double vi = last && side != 0 ? -side * p.v_max : prev + ai;
    const double a = vi - prev;
    x += p.dt * vi;
    // A clipped sample sits on its bound up to the round-off of prev + a_i (and the pinned last
    // sample up to that of the sum): 1e-12 relative, far below the solvers' 1e-10.
    ok = ok && std::abs(a) <= dv * (1.0 + 1e-12) && ((last && side != 0) || std::abs(vi) <= v_lim) &&
         (last || (x >= x_lo && x <= x_up));  // otherwise not a KKT point of this working set
    v[i] = vi;
    acc2 += a * a;
    prev = vi;
  }
  cost = 0.5 * (prev - p.v_target) * (prev - p.v_target) + 0.5 * p.rho * acc2;
  return ok;
}

int side_of(double clip) { return clip < 0.0 ? 1 : clip > 0.0 ? -1 : 0; }

}  // namespace

bool solve_axis_closed_form(const AxisPlannerProblem& p, Eigen::Ref<Eigen::VectorXd> v,
                            AxisClosedForm& out, bool clip) noexcept {
  if (!valid(p, v.size())) return false;
  double alpha = 0.0, beta = 0.0;
  int steps = 0, side = 0;
  Clip c;
  const bool found = settle(p, clip, side, alpha, beta, c, steps) ||
                     (clip && (side = 0, bang_bang(p, alpha, beta, c)));
  out = AxisClosedForm{};
  if (!found) return false;
  out = AxisClosedForm{side, c.n1, side_of(c.c1), c.n2, side_of(c.c2), steps, 0.0};
  if (!evaluate(p, side, c, alpha, beta, v, out.cost)) {
    out.cost = 0.0;
    out.relaxed = true;
    return false;
  }
  return true;
}

}  // namespace imacatch::qp
