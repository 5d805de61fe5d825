// imacatch learn DIR --out model.json [--components K|auto] [--seed N] [--keep 4]: the offline
// stiffness learning of the post-catch phase (learning/learning_pipeline.hpp) on the *.csv
// demonstrations of DIR; writes the model JSON and prints a summary: K used, BIC per K, EM
// iterations and log-likelihood, d_h, stroke time, learned K_z at the catch and at the end.
#include "command_registry.hpp"

#include "imacatch/learning/error.hpp"
#include "imacatch/learning/learning_pipeline.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <iostream>
#include <memory>
#include <string>

namespace {

using namespace imacatch;

struct LearnOptions {
  std::string dir;
  std::string out;
  std::string components = "8";
  std::uint64_t seed = learning::kDefaultLearnSeed;
  int keep = 4;
};

learning::LearnSettings settings_from(const LearnOptions& o) {
  learning::LearnSettings s;
  s.em.seed = o.seed;
  s.keep_trials = o.keep;
  if (o.components == "auto") {
    s.auto_components = true;
  } else {
    std::size_t used = 0;
    int k = 0;
    try {
      k = std::stoi(o.components, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != o.components.size() || k < 1) {
      throw app::CommandError("--components: expected a positive integer or 'auto', got '" +
                              o.components + "'", 2);
    }
    s.components = k;
  }
  return s;
}

void run_learn(const LearnOptions& o) {
  const learning::LearnSettings s = settings_from(o);
  learning::LearnResult r;
  try {
    r = learning::learn_from_directory(o.dir, s);
    learning::save_stiffness_model(r.model, o.out);
  } catch (const learning::LearningError& e) {
    throw app::CommandError(e.what(), 2);
  }
  const auto& md = r.model.metadata;
  nlohmann::json out;
  out["model"] = o.out;
  out["components"] = r.model.gmm.components();
  out["components_rule"] = md.components_rule;
  nlohmann::json bic = nlohmann::json::array();
  for (const auto& e : md.bic) {
    bic.push_back({{"components", e.components}, {"bic", e.bic},
                   {"log_likelihood", e.log_likelihood}, {"iterations", e.iterations}});
  }
  out["bic"] = bic;
  out["log_likelihood"] = md.log_likelihood;
  out["em_iterations"] = md.em_iterations;
  out["em_converged"] = md.em_converged;
  out["samples"] = md.samples;
  out["trials_total"] = md.trials_total;
  out["trials_used"] = md.trials_used;
  out["d_h_m"] = r.model.d_h_m;
  out["stroke_time_s"] = r.model.stroke_time_s;
  out["K_z_catch_N_per_m"] = r.K_z_catch;
  out["K_z_end_N_per_m"] = r.K_z_end;
  out["seed"] = md.seed;
  std::cout << out.dump(2) << "\n";
}

void setup_learn(CLI::App& sub) {
  auto opts = std::make_shared<LearnOptions>();
  sub.add_option("dir", opts->dir, "directory of demonstration *.csv files")->required();
  sub.add_option("--out", opts->out, "model JSON to write")->required();
  sub.add_option("--components", opts->components,
                 "GMM components K, or 'auto' to choose K in 1..10 by BIC (default 8)");
  sub.add_option("--seed", opts->seed, "EM (k-means++) seed (default 1)");
  sub.add_option("--keep", opts->keep, "most consistent trials kept (default 4)")
      ->check(CLI::PositiveNumber);
  sub.callback([opts] { run_learn(*opts); });
}

const app::CommandRegistrar reg{
    "learn", "Learn the human variable stiffness GMM (post-catch) from demonstrations",
    &setup_learn};

}  // namespace
