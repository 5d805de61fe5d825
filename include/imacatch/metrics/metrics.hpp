#pragma once
// The paper's catching metrics (tab:1d-metrics-results, tab:1dDIM-metrics-results) from a 1 kHz
// trial log. A metric that does not apply, or needs data the log lacks, is empty (null in JSON).
//
// Definitions (the paper's "Metrics definition" section; the window W = [t_c, t_c + Δt_poc) starts
// at the effective impact t_c, the first row in contact):
//  - LOI  = Σ_W |F_z − F_w| dt, F_w = m g the ball's weight (the F/T reading is tared).
//  - DRI  = (1 + (2π/δ)²)^(−1/2), δ = ln(f_p1 / f_p2), f_p1, f_p2 the first two peaks of F_z in W
//           (see find_force_peaks) that stand at least Δ above F_w. Reported signed, δ/√(4π²+δ²): negative when the second peak
//           is higher than the first. Null when W holds fewer than two peaks.
//  - BTI  = Σ_W dt over the rows without contact, in ms.
//  - F_max = max_W |F_z|.
//  - VME  = |ẋ_a − ẋ_o| at the effective impact, taken on the row before the first contact row
//           (a contact lasts a few ms: on the first contact row the ball is already braking).
//  - x̃    = |x_a(t_c) − x_o^{t_c}|: the basket at the first contact row against the estimated
//           catching point, the last finite xc_est_* the pipeline logged at or before that row
//           (TrialLog::x_c_est_m when the log has none).
//  - ADIM = mean of the finite w_fd samples in W (1/Δt ∫ w_fd dt over the POC window, the same
//           "impact until steady state" interval as LOI).
//  - τ_max = max_j max_t |τ_j|, Σ τ_RMS = Σ_j √(mean_t τ_j²), over the rows from the release on
//           (NaN samples skipped); per-joint values are kept for the polar plots.
//  - m_u_impact_kg: the reflected mass m_u (eq:rmm_def, m_u_kg column) on the row before the
//    impact (the arm's configuration the ball meets).
//  - torque_saturated / box_limited: number of rows with the flag (the controller clamped its
//    torque to tau_max / the joint box kept the CLIK from its target); plan_status_counts and
//    controller_status_counts: rows per status word (plan_status only on re-plan rows); all four
//    over the rows before a safety lock (a locked robot is braked and takes no commands).
//  - success: no safety lock, and over the last 50 ms the ball at rest relative to the basket
//    (< rest_speed_mps on every row), its height above the basket constant within rest_gap_m, and
//    never two rows in a row without contact (a single row without contact between rows in
//    contact is the contact solver's chatter of a resting ball, a 1 ms flight reaches 1.2 um; a
//    bounce of 0.1 mm already lasts 9 ms).
// LOI, DRI and BTI need the whole window and a robot that was not locked: null otherwise.
#include "imacatch/metrics/trial_log.hpp"

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace imacatch::metrics {

struct MetricParams {
  double t_poc_s = 0.2;            // Δt_poc: window after the impact for LOI, DRI, BTI, F_max, ADIM
  double force_threshold_N = 3.0;  // impact when no contact flag is logged
  double rest_speed_mps = 0.05;    // success: ball speed relative to the basket at the end
  double rest_time_s = 0.05;       // success: at rest for this long at the end
  double rest_gap_m = 1e-3;        // success: height variation above the basket over that time
  double gravity_mps2 = 9.81;
  // Peak detection (find_force_peaks): hysteresis Δ = max(peak_min_N, peak_noise_sigmas σ,
  // peak_rel · max F_z), σ the F_z noise estimated on the rows before the impact.
  double peak_min_N = 0.5;
  double peak_noise_sigmas = 6.0;
  double peak_rel = 0.1;
};

struct TrialMetrics {
  bool success = false;
  bool safety_lock = false;
  std::string lock_reason;
  std::optional<double> LOI_Ns, DRI, BTI_ms, F_max_N, VME_mps, x_err_m, ADIM, tau_max_Nm, tau_rms_sum_Nm,
      t_contact_s, t_c_est_s;
  // Details behind the headline numbers.
  std::optional<std::array<double, 7>> tau_max_joint_Nm, tau_rms_joint_Nm;
  std::optional<double> f_peak1_N, t_peak1_s, f_peak2_N, t_peak2_s;  // DRI's peaks
  std::optional<double> m_u_impact_kg;
  // |Kalman estimate - true ball| 100 ms before the impact (estimate_error_before_impact).
  std::optional<double> estimate_error_norm_m;
  // Basket normal vs the reversed incoming velocity on the tick before the impact (deg); null
  // without the normal columns.
  std::optional<double> normal_angle_deg;
  int torque_saturated = 0, box_limited = 0;
  std::map<std::string, int> plan_status_counts, controller_status_counts;
};

TrialMetrics compute_metrics(const TrialLog& log, const MetricParams& params = {});

// The Kalman estimate minus the true ball centre (m, per axis) lead_s before the impact (the first
// row in contact); empty without an impact or without an estimate then.
std::optional<Eigen::Vector3d> estimate_error_before_impact(const TrialLog& log, double lead_s);

// Index of the effective impact: the first row in contact (or, without contact data, the first
// row whose force norm exceeds the threshold); empty when there is none.
std::optional<std::size_t> impact_index(const TrialLog& log, const MetricParams& params);

struct ForcePeak {
  std::size_t index;
  double value_N;
};
// Peaks of a force signal, robust to sensor noise: a hysteresis (peak-valley) detector. Walking
// forward, the running maximum becomes a peak once the signal has fallen `delta` below it, then
// the running minimum becomes a valley once the signal has risen `delta` above it, and so on.
// Noise smaller than delta peak to peak cannot create or split a peak; a maximum the signal has
// not yet left by delta when the samples end is not a peak. The first sample may start a peak.
std::vector<ForcePeak> find_force_peaks(const std::vector<double>& f, double delta);

}  // namespace imacatch::metrics
