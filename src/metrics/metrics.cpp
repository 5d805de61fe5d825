#include "imacatch/metrics/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace imacatch::metrics {

std::optional<std::size_t> impact_index(const TrialLog& log, const MetricParams& params) {
  bool any_contact = false;
  for (const auto& r : log.rows) any_contact = any_contact || r.in_contact;
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    const auto& r = log.rows[i];
    if (any_contact ? r.in_contact : r.F_N.norm() > params.force_threshold_N) return i;
  }
  return std::nullopt;
}

TrialMetrics compute_metrics(const TrialLog& log, const MetricParams& params) {
  TrialMetrics m;
  m.safety_lock = log.safety_lock;
  m.lock_reason = log.lock_reason;
  m.t_c_est_s = log.t_c_est_s;
  if (log.rows.empty()) return m;
  const double dt = log.dt_s;

  // Joint effort over the trial from the release on: τ_max and Σ_j τ_RMS,j.
  {
    double tau_max = 0.0;
    std::array<double, 7> sq{};
    std::size_t n = 0;
    for (const auto& r : log.rows) {
      if (r.t_s < log.t_release_s) continue;
      for (int j = 0; j < 7; ++j) {
        tau_max = std::max(tau_max, std::abs(r.tau_Nm[j]));
        sq[j] += r.tau_Nm[j] * r.tau_Nm[j];
      }
      ++n;
    }
    if (n > 0) {
      double sum = 0.0;
      for (double s : sq) sum += std::sqrt(s / static_cast<double>(n));
      m.tau_max_Nm = tau_max;
      m.tau_rms_sum_Nm = sum;
    }
  }

  const auto imp = impact_index(log, params);
  if (imp) {
    const auto& c = log.rows[*imp];
    m.t_contact_s = c.t_s;
    // VME: basket minus ball velocity at the effective impact, taken on the last tick before the
    // contact (a contact lasts a few ms: on the first contact tick the ball is already braking).
    const auto& pre = log.rows[*imp > 0 ? *imp - 1 : *imp];
    m.VME_mps = (pre.v_mps - pre.ball_v_mps).norm();
    if (log.x_c_est_m) m.x_err_m = (c.x_m - *log.x_c_est_m).norm();

    // Window [t_impact, t_impact + Δt_poc): F_max, LOI = ∫|F_z − F_w| dt, BTI = Σ Δt without contact.
    // LOI and BTI need the whole window and a robot that was not locked by its safety.
    const double f_w = log.ball_mass_kg * params.gravity_mps2;
    const double t_end = c.t_s + params.t_poc_s;
    double f_max = 0.0, loi = 0.0, bti = 0.0;
    bool window_complete = false, locked_in_window = false;
    for (std::size_t i = *imp; i < log.rows.size(); ++i) {
      const auto& r = log.rows[i];
      if (r.t_s >= t_end - 1e-12) {
        window_complete = true;
        break;
      }
      f_max = std::max(f_max, std::abs(r.F_N.z()));
      loi += std::abs(r.F_N.z() - f_w) * dt;
      if (!r.in_contact) bti += dt;
      locked_in_window = locked_in_window || r.safety_locked;
    }
    m.F_max_N = f_max;
    if (window_complete && !locked_in_window && !log.safety_lock) {
      m.LOI_Ns = loi;
      m.BTI_ms = bti * 1e3;
    }
  }

  const auto& last = log.rows.back();
  m.success = !log.safety_lock && last.in_contact && (last.ball_v_mps - last.v_mps).norm() < params.rest_speed_mps;
  return m;
}

}  // namespace imacatch::metrics
