// BM_VmPlannerSolve: the velocity-matching planner (all 6 axes) re-planned every Delta t_p over
// whole receding-horizon runs from the 1 kHz interpolated reference, T_p from ~60-70 (throws) or
// ~25 (drop) down to 1. Each benchmark iteration is one plan() call; the flights are replayed
// over and over.
//
// Counters (microseconds): median_us / p99_us / max_us of the warm re-plans of all replays (max_us
// includes OS preemption on shared cores); worst_tick_us = the slowest tick of the flights, each
// tick timed by its fastest replay (every replay of a tick does the same work, so this is the
// algorithm's worst case with the preemption removed); first_plan_median_us and
// first_plan_worst_us (fastest replay, slowest flight) of the first (cold) plan of a flight.
// Goal: worst <= 20 us.
//
// Flights: the paper's 1-D drop (released at rest from 0.67 m), one 2-D throw in the y-z plane
// (from (y, z) = (-1.5, 0.45) m at (1.74, 2.9) m/s: apex 0.88 m, 1.07 m travel in y, T_p 62), and
// 16 seeded throws randomised like the paper's (DESIGN.md: the Kalman guess [p_z, pdot_z, p_y,
// pdot_y] = [0.3, 1, -1.6, 2.5]; the throws rose to 0.84-0.98 m and travelled 1.02-1.12 m in y):
// release at y in [-1.7, -1.5] m, z in [0.25, 0.45] m, apex and travel drawn in those ranges.
// Throw3DFacing (issue 18): the same throws with a lateral velocity in +-0.44 m/s (throw-3d-lateral.yaml)
// and the basket facing the ball (planning::to_facing_catch_target, tilt <= 45 degrees): the
// orientation axes are planned too instead of resting at 0. Throw3DFacing64: 64 more such throws
// (another seed). Thrower3DFacing: 64 throws from 1.5-2.5 m (thrower_throws below).
// Throw3DConfigFacing: 64 throws of configs/throw-3d.yaml (the thrower 1.5-2.5 m from the robot,
// experiment::draw_throw / aimed_throw with the config's ranges, seeds 1-64), from its start
// (0.5, -0.3, 0.47), with the config's speed caps (throw3d_config_limits); Throw3DConfigFacing256:
// 256 more (seeds 1001-1256), not used to design the first-plan warm starts. The other sets plan
// at the default limits (1 m/s, 6 m/s^2 per linear axis, 2.5 rad/s, 25 rad/s^2).
#include "imacatch/experiment/thrower.hpp"
#include "imacatch/planning/catch_target.hpp"
#include "imacatch/planning/reference_interpolator.hpp"
#include "imacatch/planning/velocity_matching_planner.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace {

using namespace imacatch::planning;

constexpr double kG = 9.81;

struct Flight {
  Eigen::Vector3d p0, v0;
  double catch_z = 0.35 + 0.031;  // ball centre at the catching height
  double tc() const {
    return (v0.z() + std::sqrt(v0.z() * v0.z() + 2 * kG * (p0.z() - catch_z))) / kG;
  }
  CatchTarget target(double t) const {
    // A converging estimate: t_c off by up to 3 ms early on.
    const double tcv = tc() + 0.003 * std::exp(-t / 0.05);
    Eigen::Vector3d p = p0 + v0 * tcv + Eigen::Vector3d(0, 0, -0.5 * kG * tcv * tcv);
    p.z() = 0.35;
    return {tcv, p, v0 + Eigen::Vector3d(0, 0, -kG * tcv)};
  }
};

std::vector<Flight> paper_like_throws(int count, unsigned seed, double lateral_mps = 0.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<Flight> out;
  for (int n = 0; n < count; ++n) {
    const double z0 = 0.25 + 0.2 * U(rng), apex = 0.84 + 0.14 * U(rng);
    const double travel = 1.02 + 0.10 * U(rng);
    Flight f{Eigen::Vector3d(0.45, -1.7 + 0.2 * U(rng), z0),
             Eigen::Vector3d(0.0, 0.0, std::sqrt(2 * kG * (apex - z0)))};
    f.v0.y() = travel / f.tc();
    f.v0.x() = lateral_mps * (2.0 * U(rng) - 1.0);
    out.push_back(f);
  }
  return out;
}

// Throws from a thrower 1.5-2.5 m from the aim point (configs/throw-3d.yaml before its distance
// was read from the robot; a harder set than the config's now): released at 0.9-1.1 m from a
// point at that distance and an azimuth of +-30 degrees about -y of an aim point within
// +-0.2 m of the basket's start (x, y), flight times 0.45-0.8 s.
std::vector<Flight> thrower_throws(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<Flight> out;
  for (int n = 0; n < count; ++n) {
    const Eigen::Vector3d aim(0.45 + 0.4 * (U(rng) - 0.5), 0.4 * (U(rng) - 0.5), 0.35 + 0.031);
    const double d = 1.5 + U(rng), az = (U(rng) - 0.5) * 1.0472, tf = 0.45 + 0.35 * U(rng);
    const Eigen::Vector3d p0 = aim + Eigen::Vector3d(d * std::sin(az), -d * std::cos(az), 0.0) +
                               Eigen::Vector3d(0, 0, 0.9 + 0.2 * U(rng) - aim.z());
    Flight f{p0, (aim - p0) / tf + Eigen::Vector3d(0, 0, 0.5 * kG * tf)};
    out.push_back(f);
  }
  return out;
}

// The throws of configs/throw-3d.yaml: its `ball.throw` ranges, seeds seed0 .. seed0 + count - 1.
std::vector<Flight> config_thrower_throws(int count, std::uint64_t seed0) {
  imacatch::experiment::ThrowerScenario t;  // its defaults are the config's ranges; the distance from the base as there
  t.enabled = true;
  t.distance_from = imacatch::experiment::ThrowerScenario::From::base;
  std::vector<Flight> out;
  for (int n = 0; n < count; ++n) {
    const auto r = imacatch::experiment::aimed_throw(t, imacatch::experiment::draw_throw(t, seed0 + n), 0.031, kG);
    out.push_back(Flight{r.position_m, r.velocity_mps});
  }
  return out;
}

// The target the pipeline gives the planner: horizontal (the paper) or facing the ball.
CatchTarget target_of(const Flight& f, double t, bool facing) {
  const CatchTarget c = f.target(t);
  if (!facing) return c;
  imacatch::estimation::CatchPrediction p;
  p.t_c = c.t_c;
  p.position = c.position;
  p.ball_position = c.position + Eigen::Vector3d(0, 0, 0.031);
  p.velocity = c.velocity;
  return to_facing_catch_target(p, 0.7854, 0.031);
}

// The planner limits of configs/throw-3d.yaml's trials (experiment/trial_setup.cpp): the box
// corners at controller.cartesian_speed_fraction (0.6 there) of Franka's 1.7 m/s and 2.5 rad/s,
// three linear axes and two orientation axes moving.
PlannerConfig throw3d_config_limits() {
  PlannerConfig cfg;
  const double fraction = 0.6;
  cap_corner_speed(cfg.limits, 0, 3, fraction * 1.7);
  cap_corner_speed(cfg.limits, 3, 2, fraction * 2.5);
  return cfg;
}

void run(benchmark::State& state, const std::vector<Flight>& flights, bool facing = false,
         const Eigen::Vector3d& start = Eigen::Vector3d(0.45, 0.0, 0.47), const PlannerConfig& cfg = {}) {
  VelocityMatchingPlanner vm(cfg);
  ReferenceInterpolator interp(cfg.T_max, cfg.limits.a_max);
  std::vector<double> us, cold;
  us.reserve(1 << 20);
  cold.reserve(1 << 16);
  std::vector<std::vector<double>> fastest(flights.size());  // per flight and tick
  for (std::size_t i = 0; i < flights.size(); ++i) {
    fastest[i].assign(static_cast<std::size_t>(flights[i].tc() / cfg.dt_p) + 1,
                      std::numeric_limits<double>::infinity());
  }
  ReferenceState s0;
  s0.x << start.x(), start.y(), start.z(), 0.0, 0.0, 0.0;
  std::size_t fi = 0;
  int k = 0, max_T = 0;
  interp.reset(s0);
  vm.reset();
  for (auto _ : state) {
    const Flight& f = flights[fi];
    const double t = k * cfg.dt_p;
    const ReferenceState now = interp.sample(t);
    const CatchTarget c = target_of(f, t, facing);
    const auto t0 = std::chrono::steady_clock::now();
    const PlanStatus st = vm.plan(now, c);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(st);
    if (st != PlanStatus::frozen) interp.load(vm.current_plan());
    max_T = std::max(max_T, vm.current_plan().T);
    const double d = std::chrono::duration<double, std::micro>(t1 - t0).count();
    state.SetIterationTime(d * 1e-6);
    if (k == 0) {
      cold.push_back(d);  // first plan of a flight: no warm start from a previous tick
    } else if (st != PlanStatus::frozen) {
      us.push_back(d);
    }
    if (st != PlanStatus::frozen) {
      auto& best = fastest[fi][static_cast<std::size_t>(k)];
      best = std::min(best, d);
    }
    ++k;
    if (k >= static_cast<int>(fastest[fi].size())) {  // next flight
      k = 0;
      fi = (fi + 1) % flights.size();
      interp.reset(s0);
      vm.reset();
    }
  }
  std::sort(us.begin(), us.end());
  if (!us.empty()) {
    state.counters["median_us"] = us[us.size() / 2];
    state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
    state.counters["max_us"] = us.back();
    state.counters["T_p_max"] = max_T;
  }
  double worst = 0.0, worst_first = 0.0;
  for (const auto& ticks : fastest) {
    if (std::isfinite(ticks[0])) worst_first = std::max(worst_first, ticks[0]);
    for (double d : ticks) {
      if (std::isfinite(d)) worst = std::max(worst, d);
    }
  }
  state.counters["worst_tick_us"] = worst;
  state.counters["first_plan_worst_us"] = worst_first;
  std::sort(cold.begin(), cold.end());
  if (!cold.empty()) state.counters["first_plan_median_us"] = cold[cold.size() / 2];
}

void BM_VmPlannerSolve_Drop1D(benchmark::State& state) {
  run(state, {Flight{Eigen::Vector3d(0.45, 0.0, 0.67), Eigen::Vector3d::Zero()}});
}
void BM_VmPlannerSolve_Throw2D(benchmark::State& state) {
  run(state, {Flight{Eigen::Vector3d(0.45, -1.5, 0.45), Eigen::Vector3d(0.0, 1.74, 2.9)}});
}
void BM_VmPlannerSolve_Throw2DRandom(benchmark::State& state) {
  run(state, paper_like_throws(16, 2024));
}
void BM_VmPlannerSolve_Throw3DFacing(benchmark::State& state) {
  run(state, paper_like_throws(16, 2024, 0.44), /*facing=*/true);
}
void BM_VmPlannerSolve_Throw3DFacing64(benchmark::State& state) {  // 64 more lateral throws
  run(state, paper_like_throws(64, 7, 0.44), /*facing=*/true);
}
void BM_VmPlannerSolve_Thrower3DFacing(benchmark::State& state) {
  run(state, thrower_throws(64, 11), /*facing=*/true);
}
void BM_VmPlannerSolve_Throw3DConfigFacing(benchmark::State& state) {
  run(state, config_thrower_throws(64, 1), /*facing=*/true, Eigen::Vector3d(0.5, -0.3, 0.47), throw3d_config_limits());
}
void BM_VmPlannerSolve_Throw3DConfigFacing256(benchmark::State& state) {  // 256 more, seeds 1001-1256
  run(state, config_thrower_throws(256, 1001), /*facing=*/true, Eigen::Vector3d(0.5, -0.3, 0.47),
      throw3d_config_limits());
}
BENCHMARK(BM_VmPlannerSolve_Drop1D)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_VmPlannerSolve_Throw2D)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_VmPlannerSolve_Throw2DRandom)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_VmPlannerSolve_Throw3DFacing)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_VmPlannerSolve_Throw3DFacing64)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_VmPlannerSolve_Thrower3DFacing)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_VmPlannerSolve_Throw3DConfigFacing)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_VmPlannerSolve_Throw3DConfigFacing256)->UseManualTime()->Unit(benchmark::kMicrosecond);

}  // namespace
