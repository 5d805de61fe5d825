#include "imacatch/metrics/metrics_json.hpp"

namespace imacatch::metrics {

namespace {
nlohmann::json opt(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }
nlohmann::json opt7(const std::optional<std::array<double, 7>>& v) {
  return v ? nlohmann::json(std::vector<double>(v->begin(), v->end())) : nlohmann::json(nullptr);
}
}  // namespace

nlohmann::json metrics_to_json(const TrialMetrics& m) {
  nlohmann::json j;
  j["success"] = m.success;
  j["safety_lock"] = m.safety_lock;
  j["lock_reason"] = m.safety_lock ? nlohmann::json(m.lock_reason) : nlohmann::json(nullptr);
  j["LOI_Ns"] = opt(m.LOI_Ns);
  j["DRI"] = opt(m.DRI);
  j["BTI_ms"] = opt(m.BTI_ms);
  j["F_max_N"] = opt(m.F_max_N);
  j["VME_mps"] = opt(m.VME_mps);
  j["x_err_m"] = opt(m.x_err_m);
  j["estimate_error_norm_m"] = opt(m.estimate_error_norm_m);
  j["normal_angle_deg"] = opt(m.normal_angle_deg);
  j["ADIM"] = opt(m.ADIM);
  j["tau_max_Nm"] = opt(m.tau_max_Nm);
  j["tau_rms_sum_Nm"] = opt(m.tau_rms_sum_Nm);
  j["t_contact_s"] = opt(m.t_contact_s);
  j["t_c_est_s"] = opt(m.t_c_est_s);
  j["tau_max_joint_Nm"] = opt7(m.tau_max_joint_Nm);
  j["tau_rms_joint_Nm"] = opt7(m.tau_rms_joint_Nm);
  j["DRI_peaks"] = {{"f1_N", opt(m.f_peak1_N)}, {"t1_s", opt(m.t_peak1_s)}, {"f2_N", opt(m.f_peak2_N)},
                    {"t2_s", opt(m.t_peak2_s)}};
  j["m_u_impact_kg"] = opt(m.m_u_impact_kg);
  j["torque_saturated"] = m.torque_saturated;
  j["box_limited"] = m.box_limited;
  j["plan_status_counts"] = m.plan_status_counts;
  j["controller_status_counts"] = m.controller_status_counts;
  return j;
}

}  // namespace imacatch::metrics
