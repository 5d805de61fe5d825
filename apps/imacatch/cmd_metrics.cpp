// imacatch metrics LOG.csv [--t-poc S] [--force-threshold N]
// Recomputes the metrics of a trial from its log (DESIGN.md contract) and prints them as the JSON
// of metrics.json (the metric keys; metrics that need data the log lacks are null).
#include "command_registry.hpp"
#include "support_outputs.hpp"

#include "imacatch/metrics/metrics.hpp"
#include "imacatch/metrics/trial_log.hpp"

#include <iostream>
#include <memory>

namespace {

struct MetricsOptions {
  std::string log;
  double t_poc_s = 0.2;
  double force_threshold_N = 3.0;
};

void setup_metrics(CLI::App& sub) {
  auto opts = std::make_shared<MetricsOptions>();
  sub.add_option("log", opts->log, "log.csv of a trial (the run schema; a real robot's log in that schema works too)")
      ->required();
  sub.add_option("--t-poc", opts->t_poc_s, "Δt_poc in s: the window after the impact (default: the paper's 0.2)")
      ->check(CLI::PositiveNumber);
  sub.add_option("--force-threshold", opts->force_threshold_N,
                 "impact force threshold in N, used when the log has no contact flags (default 3)")
      ->check(CLI::PositiveNumber);
  sub.callback([opts] {
    using namespace imacatch;
    metrics::TrialLog log;
    try {
      log = metrics::read_csv(std::filesystem::path(opts->log));
    } catch (const metrics::CsvError& e) {
      throw app::CommandError(e.what(), 2);
    }
    metrics::MetricParams params;
    params.t_poc_s = opts->t_poc_s;
    params.force_threshold_N = opts->force_threshold_N;
    std::cout << app::metrics_to_json(metrics::compute_metrics(log, params)).dump(2) << "\n";
  });
}

const imacatch::app::CommandRegistrar reg{"metrics", "recompute a trial's metrics from its log.csv (JSON on stdout)",
                                          &setup_metrics};

}  // namespace
