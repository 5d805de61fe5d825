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

// First plans through the plateau and relaxed-line warm starts (configs/throw-3d.yaml's caps, a
// reversal in y, a tilt on the pitch axis; test_vm_planner.cpp has the same throw): each a cold
// first plan after reset(), counted after a warm-up.
TEST(PlanningAllocations, FirstPlansOnAVelocityPlateauAllocateNothing) {
  PlannerConfig cfg;
  cap_corner_speed(cfg.limits, 0, 3, 0.6 * 1.7);
  cap_corner_speed(cfg.limits, 3, 2, 0.6 * 2.5);
  VelocityMatchingPlanner vm(cfg);
  ReferenceState s;
  s.x << 0.5, -0.3, 0.47, 0.0, 0.0, 0.0;
  CatchTarget c{0.6633, Eigen::Vector3d(0.3666, -0.5307, 0.35), Eigen::Vector3d(-0.9, 1.027, -3.18)};
  c.orientation = Eigen::Vector3d(0.2684, 0.6482, 0.0);
  std::size_t counted = 0;
  for (int run = 0; run < 4; ++run) {
    vm.reset();
    c.t_c = 0.6633 - 0.01 * run;  // another horizon each run
    imacatch::test::AllocationScope scope;
    ASSERT_EQ(vm.plan(s, c), PlanStatus::catch_plan);
    if (run > 0) counted += scope.count();
    EXPECT_EQ(vm.axis_qp(1).info().iterations, 1) << "run " << run;  // the plateau guess held
  }
  EXPECT_EQ(counted, 0u);
}

}  // namespace
}  // namespace imacatch::planning
