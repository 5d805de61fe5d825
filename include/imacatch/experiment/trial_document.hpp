#pragma once
// A trial's metrics.json document (DESIGN.md's outside contract), built in the library so that
// the library can produce and test its own outputs: the paper's metrics recomputed from the log
// exactly as written to log.csv (so `imacatch metrics DIR/log.csv` reproduces them bit for bit),
// plus the scenario, method, seed, simulated time, safety margins and timing.
#include <string>

#include <nlohmann/json.hpp>

#include "imacatch/experiment/scenario.hpp"
#include "imacatch/experiment/trial.hpp"
#include "imacatch/metrics/metrics.hpp"

namespace imacatch::experiment {

metrics::MetricParams metric_params(const Scenario& scenario);

// The metrics of the log as written to CSV (the text is returned in *csv_out if given). A physics
// failure (result.sim_error) is never a success.
metrics::TrialMetrics trial_metrics(const TrialResult& result, const Scenario& scenario, std::string* csv_out = nullptr);

// {"controller_tick_us": {median, p99, max}, "wall_s"}: the only non-deterministic part.
nlohmann::json timing_json(const TrialResult& result);

// metrics_to_json(m) + sim_error (when the physics failed), scenario, method, seed, simulated_s,
// safety_margins and timing.
nlohmann::json trial_document(const TrialResult& result, const Scenario& scenario, const metrics::TrialMetrics& m);

}  // namespace imacatch::experiment
