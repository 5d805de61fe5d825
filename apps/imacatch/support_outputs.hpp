#pragma once
// Writing a trial's outputs: metrics.json, log.csv, report.png (DESIGN.md contract).
#include "imacatch/catcher/trial.hpp"
#include "imacatch/metrics/metrics.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace imacatch::app {

nlohmann::json metrics_to_json(const metrics::TrialMetrics& m);

// Writes log.csv and metrics.json into dir (created if missing); returns the metrics JSON.
nlohmann::json write_trial_outputs(const catcher::TrialResult& result, const catcher::Scenario& scenario,
                                   const std::filesystem::path& dir);

// Renders report.png from dir/log.csv with gnuplot. Returns "" on success, else the reason
// (gnuplot missing or failed); the other outputs are never affected.
std::string write_report_png(const std::filesystem::path& dir, const nlohmann::json& metrics,
                             const std::string& title);

}  // namespace imacatch::app
