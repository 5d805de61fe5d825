// BM_ControllerTick: one HqpController::update (model update + CLIK + DIM with its
// finite-difference gradient + joint-limit box + HQP + joint impedance), 7 DoF, along a moving
// reference in the testbed (the plant step is outside the timed region). A manual timing loop
// over 20k ticks reports median, p99 and max per tick as counters (seconds -> shown in us).
#include <algorithm>
#include <chrono>
#include <vector>

#include <benchmark/benchmark.h>

#include "imacatch/control/hqp_controller.hpp"
#include "imacatch/model/mujoco_robot_model.hpp"
#include "imacatch/sim/testbed.hpp"

namespace {

using namespace imacatch::control;
using imacatch::model::MujocoRobotModel;

void BM_ControllerTick(benchmark::State& state) {
  // range(0): 0 no redundancy level, 1 DIM (maximise w_fd), 2 RMM (minimise m_u, analytic gradient).
  const bool dim = state.range(0) != 0;
  const int components = static_cast<int>(state.range(1));
  imacatch::sim::TestbedConfig tc;
  tc.ball.position_m = Eigen::Vector3d(-1.0, -1.0, 0.031);
  imacatch::sim::Testbed tb(tc);
  MujocoRobotModel model(tb.model()), scratch(tb.model());
  HqpControllerConfig cc;
  cc.dim = dim;
  cc.dim_task.components_per_tick = components;
  if (state.range(0) == 2) cc.dim_task.objective = ImpactObjective::rmm;
  HqpController ctrl(cc, model, dim ? &scratch : nullptr);
  model.update(tb.measure().q, Vec7::Zero());
  CartesianReference ref;
  const Eigen::Vector3d x0 = model.catch_position();
  ref.R_d = model.catch_rotation();
  constexpr int kTicks = 20000;
  std::vector<double> t(kTicks), tq(kTicks), tm(kTicks);
  for (auto _ : state) {
    tb.reset();
    ctrl.reset(tb.measure().q, tb.measure().dq);
    for (int k = 0; k < kTicks; ++k) {
      // 0.05 m sinusoid in z, period 2 s (peak 0.16 m/s): a moving reference, limits inactive.
      const double w = 3.14159265358979 , s = std::sin(w * k * 1e-3);
      ref.x_d = x0 + Eigen::Vector3d(0, 0, 0.05 * s);
      ref.xdot_d.setZero();
      ref.xdot_d(2) = 0.05 * w * std::cos(w * k * 1e-3);
      const auto& m = tb.measure();
      const auto t0 = std::chrono::steady_clock::now();
      const ControllerStatus st = ctrl.update(m.q, m.dq, ref);
      const auto t1 = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(st);
      t[static_cast<std::size_t>(k)] = std::chrono::duration<double>(t1 - t0).count();
      tq[static_cast<std::size_t>(k)] = ctrl.diagnostics().qp_time_s;
      const auto t2 = std::chrono::steady_clock::now();
      scratch.update(m.q, m.dq);
      tm[static_cast<std::size_t>(k)] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t2).count();
      tb.step(ctrl.torque());
    }
  }
  std::sort(t.begin(), t.end());
  state.counters["median_us"] = t[kTicks / 2] * 1e6;
  state.counters["p99_us"] = t[static_cast<std::size_t>(kTicks * 0.99)] * 1e6;
  state.counters["max_us"] = t.back() * 1e6;
  state.counters["hqp_levels"] = ctrl.levels();
  std::sort(tq.begin(), tq.end());
  std::sort(tm.begin(), tm.end());
  state.counters["hqp_median_us"] = tq[kTicks / 2] * 1e6;
  state.counters["model_update_median_us"] = tm[kTicks / 2] * 1e6;
}
// dim: 0 none / 1 DIM / 2 RMM; grad: DIM's finite-difference gradient components refreshed per
// tick (7 = full gradient every tick; RMM's analytic gradient is always full).
BENCHMARK(BM_ControllerTick)
    ->Args({1, 7})
    ->Args({1, 1})
    ->Args({2, 7})
    ->Args({0, 7})
    ->ArgNames({"dim", "grad"})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
