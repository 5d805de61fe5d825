// BM_TestbedStep: the 1 kHz plant step (4 physics substeps) with the ball falling onto the held
// basket, joint impedance in the loop; counter sim_s_per_wall_s = simulated seconds per wall
// second. BM_RobotModelUpdate: one MujocoRobotModel::update (M, bias, g, J, Jdot qdot).
#include <benchmark/benchmark.h>

#include "imacatch/control/joint_impedance.hpp"
#include "imacatch/model/mujoco_robot_model.hpp"
#include "imacatch/sim/testbed.hpp"

namespace {

void BM_TestbedStep(benchmark::State& state) {
  imacatch::sim::TestbedConfig cfg;
  cfg.ball.position_m = Eigen::Vector3d(0.45, 0.0, 0.47 + 0.031 + 0.2);
  cfg.safety.enabled = false;  // keep the arm moving through the impact (no brakes)
  imacatch::sim::Testbed tb(cfg);
  imacatch::model::MujocoRobotModel model(tb.model());
  imacatch::control::JointImpedance ji(imacatch::control::JointImpedanceConfig{});
  const bool with_controller = state.range(0) != 0;
  std::int64_t steps = 0;
  for (auto _ : state) {
    if (tb.time() > 1.0) {
      state.PauseTiming();
      tb.reset();
      state.ResumeTiming();
    }
    const auto& m = tb.measure();
    imacatch::sim::Vec7 tau = tb.robot_model().gravity();
    if (with_controller) {
      model.update(m.q, m.dq);
      tau = ji.compute(model, m.q, m.dq, cfg.q0, imacatch::sim::Vec7::Zero());
    }
    benchmark::DoNotOptimize(tb.step(tau));
    ++steps;
  }
  state.counters["sim_s_per_wall_s"] =
      benchmark::Counter(static_cast<double>(steps) * cfg.control_dt_s, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TestbedStep)->Arg(0)->Arg(1)->ArgName("with_controller")->UseRealTime();  // rate per wall second

void BM_RobotModelUpdate(benchmark::State& state) {
  imacatch::sim::Testbed tb(imacatch::sim::TestbedConfig{});
  imacatch::model::MujocoRobotModel model(tb.model());
  imacatch::control::Vec7 q = tb.config().q0, dq = imacatch::control::Vec7::Constant(0.3);
  for (auto _ : state) {
    model.update(q, dq);
    benchmark::DoNotOptimize(model.jdot_qdot().data());
    q(0) += 1e-9;
  }
}
BENCHMARK(BM_RobotModelUpdate);

}  // namespace
