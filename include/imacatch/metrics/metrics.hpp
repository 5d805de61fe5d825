#pragma once
// The paper's catching metrics (tab:1d-metrics-results, tab:1dDIM-metrics-results) from a 1 kHz
// trial log. A metric that does not apply, or needs data the log lacks, is empty (null in JSON).
#include "imacatch/metrics/trial_log.hpp"

#include <optional>
#include <string>

namespace imacatch::metrics {

struct MetricParams {
  double t_poc_s = 0.2;            // Δt_poc: window after the impact for LOI and BTI
  double force_threshold_N = 3.0;  // impact when no contact flag is logged
  double rest_speed_mps = 0.05;    // success: ball speed relative to the basket at the end
  double gravity_mps2 = 9.81;
};

struct TrialMetrics {
  bool success = false;
  bool safety_lock = false;
  std::string lock_reason;
  std::optional<double> LOI_Ns, DRI, BTI_ms, F_max_N, VME_mps, x_err_m, ADIM, tau_max_Nm, tau_rms_sum_Nm,
      t_contact_s, t_c_est_s;
};

TrialMetrics compute_metrics(const TrialLog& log, const MetricParams& params = {});

// Index of the effective impact: the first row in contact (or, without contact data, the first
// row whose force norm exceeds the threshold); empty when there is none.
std::optional<std::size_t> impact_index(const TrialLog& log, const MetricParams& params);

}  // namespace imacatch::metrics
