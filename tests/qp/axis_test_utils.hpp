#pragma once
// Planner-axis test problems (eq:general_QP_formulation, one axis) shared by the axis tests.
#include "imacatch/qp/axis_planner_qp.hpp"
#include "qp_test_utils.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace imacatch::qp::test {

// Feasible by construction: a random admissible trajectory defines the target; the velocity
// match is often impossible (|v_o| > v_max, as for a falling ball). Default: dt = 10 ms, rho in
// 1e-4..1e-1, box up to 5 cm beyond the path. wide: also dt in 5..10 ms, rho down to the
// planner's 1e-5 and a box up to 2 cm beyond the path (often active).
inline AxisPlannerProblem random_planner_problem(std::mt19937& rng, int T, bool wide = false) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  AxisPlannerProblem p;
  p.T = T;
  p.dt = wide ? 0.005 + 0.005 * std::abs(U(rng)) : 0.01;
  p.v_max = 1.0;
  p.a_max = 6.0;
  p.rho = std::pow(10.0, -1.0 - (wide ? 4.0 : 3.0) * std::abs(U(rng)));
  p.x0 = 0.4 + 0.1 * U(rng);
  p.v_prev = (wide ? 0.9 : 0.8) * U(rng);
  double v = p.v_prev, x = p.x0, lo = x, hi = x;
  for (int i = 0; i < T; ++i) {
    v = std::clamp(v + p.dt * p.a_max * U(rng), -p.v_max, p.v_max);
    x += p.dt * v;
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  p.x_target = x;
  const double margin = wide ? 0.02 : 0.05;
  p.x_min = lo - margin * std::abs(U(rng));
  p.x_max = hi + margin * std::abs(U(rng));
  p.v_target = 3.0 * U(rng);
  return p;
}

inline Problem to_test_problem(const DenseProblem& d) {
  Problem t;
  t.H = d.H;
  t.g = d.g;
  t.A = d.A;
  t.lb = d.lb;
  t.ub = d.ub;
  t.bl = d.bl;
  t.bu = d.bu;
  return t;
}

}  // namespace imacatch::qp::test
