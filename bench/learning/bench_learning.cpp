// BM_GmrStiffness: one real-time evaluation of the learned stiffness (eq:GMR + eq:stiffness_decom)
// with the shipped K = 8 model, as the 1 kHz controller calls it (inputs sweep the stroke).
// BM_EmFit: EM on the stiffness data of the default synthetic demonstrations (K = 8, default
// settings), i.e. the offline training step of `imacatch learn`.
#include "imacatch/learning/learning_pipeline.hpp"
#include "imacatch/learning/stiffness_model.hpp"
#include "imacatch/learning/synthetic_demonstrations.hpp"

#include <benchmark/benchmark.h>

#include <cmath>

namespace {

using namespace imacatch::learning;

void BM_GmrStiffness(benchmark::State& state) {
  const LearnedStiffnessModel model = load_stiffness_model(IMACATCH_MODEL_DIR "/stiffness_gmr.json");
  GmrStiffness eval(model);
  Eigen::Matrix3d K;
  double x = 0.0;
  const double step = std::abs(model.d_h_m) / 997.0;
  for (auto _ : state) {
    eval.stiffness(x, K);
    benchmark::DoNotOptimize(K.data());
    benchmark::ClobberMemory();
    x += step;
    if (x > std::abs(model.d_h_m)) x = 0.0;
  }
  state.counters["components"] = model.gmm.components();
}
BENCHMARK(BM_GmrStiffness);

void BM_EmFit(benchmark::State& state) {
  const SyntheticDemonstrations demos = generate_synthetic_demonstrations(kDefaultDemoSeed, kDefaultDemoTrials);
  const LearnSettings settings;
  const LearnResult r = learn_stiffness_model(demos.trials, settings);
  EmSettings em = settings.em;
  em.components = settings.components;
  int iterations = 0;
  for (auto _ : state) {
    const EmResult fit = fit_gmm(r.stiffness_data, em);
    iterations = fit.report.iterations;
    benchmark::DoNotOptimize(fit.gmm.means.data());
  }
  state.counters["samples"] = static_cast<double>(r.stiffness_data.cols());
  state.counters["em_iterations"] = iterations;
}
BENCHMARK(BM_EmFit)->Unit(benchmark::kMillisecond);

}  // namespace
