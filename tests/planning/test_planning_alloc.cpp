// Real-time shape: the VM/FP re-plans and the 1 kHz interpolator tick allocate nothing.
#include "alloc_counter.hpp"
#include "imacatch/planning/fixed_position_planner.hpp"
#include "imacatch/planning/reference_interpolator.hpp"
#include "imacatch/planning/velocity_matching_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace imacatch::planning {
namespace {

TEST(PlanningAllocations, ReplanAndInterpolatorTickAllocateNothing) {
  const PlannerConfig cfg;
  VelocityMatchingPlanner vm(cfg);
  FixedPositionPlanner fp(cfg);
  ReferenceInterpolator interp(cfg.T_max, cfg.limits.a_max);
  ReferenceState s;
  s.x << 0.45, 0.0, 0.47, 0.0, 0.0, 0.0;
  interp.reset(s);
  // Warm-up run (first factorisations), then the counted runs.
  double sink = 0.0;
  std::size_t counted = 0;
  for (int run = 0; run < 3; ++run) {
    vm.reset();
    interp.reset(s);
    imacatch::test::AllocationScope scope;
    for (int k = 0; k <= 600; ++k) {
      const double t = 1e-3 * k;
      const double tc = 0.62 + 0.005 * std::exp(-t / 0.1) * std::sin(30 * t);
      const CatchTarget c{tc, Eigen::Vector3d(0.45, -0.43 + 0.01 * std::exp(-t / 0.1), 0.35),
                          Eigen::Vector3d(0.0, 1.74, -3.1)};
      if (k % 10 == 0) {
        const ReferenceState now = interp.sample(t);
        fp.plan(now, c);
        if (vm.plan(now, c) != PlanStatus::frozen) interp.load(vm.current_plan());
        vm.hold(now);
        vm.plan(now, c);
      }
      sink += interp.sample(t).x(2);
    }
    if (run > 0) counted += scope.count();
  }
  EXPECT_EQ(counted, 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace imacatch::planning
