// BM_VmPlannerSolve: the velocity-matching planner (all 6 axes) re-planned every Delta t_p over a
// whole receding-horizon run from the 1 kHz interpolated reference, T_p from ~60 (throw) or ~25
// (drop) down to 1. Each benchmark iteration is one plan() call; counters: median / p99 / max
// (worst) of the per-call time in microseconds over the warm re-plans of all runs, and the median
// of the first (cold) plan of each flight. Goal: worst <= 20 us. max_us includes OS preemption on
// shared cores.
#include "imacatch/planning/reference_interpolator.hpp"
#include "imacatch/planning/velocity_matching_planner.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

namespace {

using namespace imacatch::planning;

struct Flight {
  Eigen::Vector3d p0, v0;
  double catch_z = 0.35 + 0.031;
  double tc() const { return (v0.z() + std::sqrt(v0.z() * v0.z() + 2 * 9.81 * (p0.z() - catch_z))) / 9.81; }
  CatchTarget target(double t) const {
    // A converging estimate: t_c off by up to 3 ms early on.
    const double tcv = tc() + 0.003 * std::exp(-t / 0.05);
    Eigen::Vector3d p = p0 + v0 * tcv + Eigen::Vector3d(0, 0, -0.5 * 9.81 * tcv * tcv);
    p.z() = 0.35;
    return {tcv, p, v0 + Eigen::Vector3d(0, 0, -9.81 * tcv)};
  }
};

void run(benchmark::State& state, const Flight& f) {
  const PlannerConfig cfg;
  VelocityMatchingPlanner vm(cfg);
  ReferenceInterpolator interp(cfg.T_max, cfg.limits.a_max);
  std::vector<double> us, cold;
  us.reserve(1 << 20);
  cold.reserve(1 << 16);
  ReferenceState s0;
  s0.x << 0.45, 0.0, 0.47, 0.0, 0.0, 0.0;
  int k = 0, max_T = 0;
  const int ticks = static_cast<int>(f.tc() / cfg.dt_p);
  interp.reset(s0);
  for (auto _ : state) {
    if (k > ticks) {
      k = 0;
      interp.reset(s0);
      vm.reset();
    }
    const double t = k * cfg.dt_p;
    const ReferenceState now = interp.sample(t);
    const CatchTarget c = f.target(t);
    const auto t0 = std::chrono::steady_clock::now();
    const PlanStatus st = vm.plan(now, c);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(st);
    if (st != PlanStatus::frozen) interp.load(vm.current_plan());
    max_T = std::max(max_T, vm.current_plan().T);
    const double d = std::chrono::duration<double, std::micro>(t1 - t0).count();
    state.SetIterationTime(d * 1e-6);
    if (k == 0) {
      cold.push_back(d);  // first plan of a flight: no useful warm start
    } else if (st != PlanStatus::frozen) {
      us.push_back(d);
    }
    ++k;
  }
  std::sort(us.begin(), us.end());
  if (!us.empty()) {
    state.counters["median_us"] = us[us.size() / 2];
    state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
    state.counters["max_us"] = us.back();
    state.counters["T_p_max"] = max_T;
  }
  std::sort(cold.begin(), cold.end());
  if (!cold.empty()) state.counters["first_plan_median_us"] = cold[cold.size() / 2];
}

void BM_VmPlannerSolve_Drop1D(benchmark::State& state) {
  run(state, Flight{Eigen::Vector3d(0.45, 0.0, 0.67), Eigen::Vector3d::Zero()});
}
void BM_VmPlannerSolve_Throw2D(benchmark::State& state) {
  run(state, Flight{Eigen::Vector3d(0.45, -1.5, 0.45), Eigen::Vector3d(0.0, 1.74, 2.9)});
}
BENCHMARK(BM_VmPlannerSolve_Drop1D)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_VmPlannerSolve_Throw2D)->UseManualTime()->Unit(benchmark::kMicrosecond);

}  // namespace
