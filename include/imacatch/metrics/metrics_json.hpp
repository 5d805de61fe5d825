#pragma once
// The metrics part of metrics.json (DESIGN.md's outside contract): one key per paper metric,
// null where the metric is undefined for the trial (no contact, a lock inside the window, ...).
// `imacatch run`, `metrics` and the trial document (experiment/trial_document.hpp) all use this one
// builder, so the key set cannot drift between them.
#include <nlohmann/json.hpp>

#include "imacatch/metrics/metrics.hpp"

namespace imacatch::metrics {

nlohmann::json metrics_to_json(const TrialMetrics& m);

}  // namespace imacatch::metrics
