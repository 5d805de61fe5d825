#include "imacatch/experiment/trial_document.hpp"

#include <cmath>
#include <sstream>

#include "imacatch/metrics/metrics_json.hpp"
#include "imacatch/metrics/trial_log.hpp"

namespace imacatch::experiment {

using namespace imacatch::catcher;  // the real-time pipeline this harness drives

metrics::MetricParams metric_params(const Scenario& scenario) {
  metrics::MetricParams params;
  params.t_poc_s = scenario.poc.t_poc_s;
  params.force_threshold_N = scenario.poc.force_threshold_N;
  return params;
}

metrics::TrialMetrics trial_metrics(const TrialResult& result, const Scenario& scenario, std::string* csv_out) {
  std::ostringstream csv;
  metrics::write_csv(result.log, csv);
  std::string text = csv.str();
  std::istringstream in(text);
  const metrics::TrialLog as_written = metrics::read_csv(in, "log.csv");
  metrics::TrialMetrics m = metrics::compute_metrics(as_written, metric_params(scenario));
  if (!result.sim_error.empty()) m.success = false;
  if (csv_out) *csv_out = std::move(text);
  return m;
}

nlohmann::json timing_json(const TrialResult& result) {
  return {{"controller_tick_us",
           {{"median", result.controller_tick.median_us},
            {"p99", result.controller_tick.p99_us},
            {"max", result.controller_tick.max_us}}},
          {"wall_s", result.wall_s}};
}

nlohmann::json trial_document(const TrialResult& result, const Scenario& scenario, const metrics::TrialMetrics& m) {
  nlohmann::json j = metrics::metrics_to_json(m);
  if (!result.sim_error.empty()) j["sim_error"] = result.sim_error;
  j["scenario"] = scenario.name;
  j["method"] = scenario.method;
  j["seed"] = scenario.seed;
  j["simulated_s"] = result.simulated_s;
  // Each safety signal's peak over its threshold (testbed SafetyPeaks): the margin behind the
  // lock / no-lock outcome (docs/lab-identification.md).
  const sim::SafetyPeaks& p = result.safety_peaks;
  j["safety_margins"] = {{"cartesian_force_ratio", p.cartesian_force_ratio},
                         {"cartesian_force_N", p.cartesian_force_N},
                         {"cartesian_torque_ratio", p.cartesian_torque_ratio},
                         {"joint_torque_ratio", p.joint_torque_ratio},
                         {"joint_torque_joint", p.joint_torque_joint},
                         {"joint_velocity_ratio", p.joint_velocity_ratio},
                         {"link_torque_ratio", p.link_torque_ratio},
                         {"ee_speed_ratio", p.ee_speed_ratio},
                         {"ee_angular_speed_ratio", p.ee_angular_speed_ratio}};
  if (const auto e = metrics::estimate_error_before_impact(result.log, 0.1))
    j["estimate_error_m"] = {{"lead_s", 0.1}, {"x", e->x()}, {"y", e->y()}, {"z", e->z()}};
  if (std::isfinite(result.catch_sigma_t_s))
    j["catch_prediction_sigma"] = {{"t_c_s", result.catch_sigma_t_s},
                                   {"x_m", result.catch_sigma_m.x()},
                                   {"y_m", result.catch_sigma_m.y()},
                                   {"z_m", result.catch_sigma_m.z()}};
  if (scenario.perception.mode == "events" && scenario.perception.cameras == 2)
    j["stereo"] = {{"fused", result.stereo_fused},
                   {"monocular", result.stereo_monocular},
                   {"rejected", result.stereo_rejected}};
  j["timing"] = timing_json(result);
  return j;
}

}  // namespace imacatch::experiment
