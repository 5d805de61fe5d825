#pragma once
// Writing a trial's outputs: metrics.json, log.csv, report.png (DESIGN.md contract), and the
// helpers the multi-trial commands (compare, sweep) share with run.
#include "support_atomic.hpp"

#include "imacatch/experiment/trial.hpp"
#include "imacatch/metrics/metrics.hpp"

#include <nlohmann/json.hpp>

#include "imacatch/experiment/trial_document.hpp"
#include "imacatch/metrics/metrics_json.hpp"

#include <filesystem>
#include <map>
#include <string>

namespace imacatch::app {

// The metric keys of the contract (success ... t_c_est_s), then the details (per-joint torques,
// DRI's peaks). `imacatch metrics LOG.csv` prints exactly this object.
// metrics_to_json (metrics/metrics_json.hpp), trial_metrics, timing_json and the document
// (experiment/trial_document.hpp) are the library's.
// Writes log.csv and metrics.json into dir (created if missing); returns the metrics JSON:
// metrics_to_json + sim_error (when the physics failed), scenario, method, seed, simulated_s and
// "timing" (timing_json). Everything outside "timing" is deterministic for a given scenario.
nlohmann::json write_trial_outputs(const experiment::TrialResult& result, const experiment::Scenario& scenario,
                                   const std::filesystem::path& dir);

// Renders report.png from dir/log.csv with gnuplot, in the layout of fig:1d_comparison_plots:
// positions (z, and y when the ball moves in y), velocities, F_z with the ball's weight, stiffness
// K_p z (and K_d z when logged), τ/τ_lim per joint; the contact instant is a red dotted line and
// the POC phase a shaded band. Returns "" on success, else the reason (gnuplot missing or failed,
// log unreadable); the other outputs are never affected.
std::string write_report_png(const std::filesystem::path& dir, const nlohmann::json& metrics,
                             const std::string& title);

// Runs a gnuplot script (written to script_path, without a `set output`) that plots into png
// (through AtomicOutput: a failed plot leaves no png); "" on success, else the reason.
std::string run_gnuplot(const std::filesystem::path& script_path, const std::filesystem::path& png,
                        const std::string& script);

// Column numbers (1-based, as gnuplot counts) of a log.csv's header, by name; empty if unreadable.
std::map<std::string, int> log_columns(const std::filesystem::path& log_csv);

// A scenario name as one folder name (run's default out/<name>): characters other than letters,
// digits, '.', '-' and '_' become '_', leading dots too (no hidden folder), and a name that is
// empty or all dots becomes "unnamed": "scenario: ../../etc" writes out/___.._etc/.
std::string output_name(const std::string& scenario_name);

// A shell-safe single-quoted string (also a valid gnuplot string literal).
std::string shell_quote(const std::string& s);

// The Panda's joint torque limits (Nm).
inline constexpr double kTauLimitNm[7] = {87, 87, 87, 87, 12, 12, 12};

}  // namespace imacatch::app
