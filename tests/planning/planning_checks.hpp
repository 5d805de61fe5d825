#pragma once
// Independent checks of a Plan against eq:general_QP_formulation's constraints.
#include "imacatch/planning/plan_types.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace imacatch::planning::test {

inline void expect_plan_within_limits(const Plan& p, const PlannerLimits& L, double tol = 1e-9) {
  for (int a = 0; a < 6; ++a) {
    double x = p.x0(a), v_prev = p.v0(a);
    for (int i = 0; i < p.T; ++i) {
      const double v = p.v(a, i);
      EXPECT_LE(std::abs(v), L.v_max(a) + tol) << "axis " << a << " i " << i;
      EXPECT_LE(std::abs(v - v_prev), L.a_max(a) * p.dt + tol) << "axis " << a << " i " << i;
      x += p.dt * v;
      EXPECT_GE(x, L.x_min(a) - tol) << "axis " << a << " i " << i;
      EXPECT_LE(x, L.x_max(a) + tol) << "axis " << a << " i " << i;
      v_prev = v;
    }
  }
}

inline PlannerLimits unbounded_box(PlannerLimits L = {}) {
  L.x_min.setConstant(-1e3);
  L.x_max.setConstant(1e3);
  return L;
}

}  // namespace imacatch::planning::test
