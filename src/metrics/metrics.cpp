#include "imacatch/metrics/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace imacatch::metrics {

namespace {
bool resting_at_end(const TrialLog& log, const MetricParams& params);

void count_statuses(const TrialLog& log, TrialMetrics& m) {
  for (const auto& r : log.rows) {
    if (r.safety_locked) break;  // a locked robot is braked: it takes no commands
    m.torque_saturated += r.torque_saturated ? 1 : 0;
    m.box_limited += r.box_limited ? 1 : 0;
    if (!r.plan_status.empty()) ++m.plan_status_counts[std::string(r.plan_status.view())];
    if (!r.controller_status.empty()) ++m.controller_status_counts[std::string(r.controller_status.view())];
  }
}
}  // namespace

std::optional<std::size_t> impact_index(const TrialLog& log, const MetricParams& params) {
  bool any_contact = false;
  for (const auto& r : log.rows) any_contact = any_contact || r.in_contact;
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    const auto& r = log.rows[i];
    if (any_contact ? r.in_contact : r.F_N.norm() > params.force_threshold_N) return i;
  }
  return std::nullopt;
}

std::vector<ForcePeak> find_force_peaks(const std::vector<double>& f, double delta) {
  std::vector<ForcePeak> peaks;
  if (f.empty()) return peaks;
  bool seeking_max = true;
  std::size_t i_max = 0, i_min = 0;
  double v_max = -INFINITY, v_min = INFINITY;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double v = f[i];
    if (std::isnan(v)) continue;
    if (v > v_max) {
      v_max = v;
      i_max = i;
    }
    if (v < v_min) {
      v_min = v;
      i_min = i;
    }
    if (seeking_max && v < v_max - delta) {
      peaks.push_back({i_max, v_max});
      seeking_max = false;
      v_min = v;
      i_min = i;
    } else if (!seeking_max && v > v_min + delta) {
      seeking_max = true;
      v_max = v;
      i_max = i;
    }
  }
  (void)i_min;
  return peaks;
}

namespace {
// F_z noise: a robust σ from the first differences of the rows before the impact (differences
// remove the smooth inertial force of an accelerating basket): σ ≈ MAD(ΔF) / 0.6745 / √2.
double noise_sigma(const TrialLog& log, std::size_t imp) {
  const std::size_t n = std::min<std::size_t>(imp, 100);
  if (n < 10) return 0.0;
  std::vector<double> d;
  for (std::size_t i = imp - n + 1; i < imp; ++i) {
    const double x = log.rows[i].F_N.z() - log.rows[i - 1].F_N.z();
    if (std::isfinite(x)) d.push_back(std::abs(x));
  }
  if (d.size() < 5) return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2] / 0.6745 / std::sqrt(2.0);
}
}  // namespace

namespace {

// Joint effort from the release on: tau_max and sum_j tau_RMS,j (NaN samples skipped).
void joint_effort(const TrialLog& log, TrialMetrics& m) {
  std::array<double, 7> mx{}, sq{};
  std::array<std::size_t, 7> n{};
  for (const auto& r : log.rows) {
    if (r.t_s < log.t_release_s - 1e-12) continue;
    for (int j = 0; j < 7; ++j) {
      const double t = r.tau_Nm[j];
      if (std::isnan(t)) continue;
      mx[j] = std::max(mx[j], std::abs(t));
      sq[j] += t * t;
      ++n[j];
    }
  }
  if (!std::all_of(n.begin(), n.end(), [](std::size_t c) { return c > 0; })) return;
  std::array<double, 7> rms{};
  double sum = 0.0;
  for (int j = 0; j < 7; ++j) {
    rms[j] = std::sqrt(sq[j] / static_cast<double>(n[j]));
    sum += rms[j];
  }
  m.tau_max_Nm = *std::max_element(mx.begin(), mx.end());
  m.tau_rms_sum_Nm = sum;
  m.tau_max_joint_Nm = mx;
  m.tau_rms_joint_Nm = rms;
}

// The pipeline's last catch estimate (t_c, x_c) at or before row est_end (NaN-free), else the log's.
bool catch_estimate(const TrialLog& log, std::size_t est_end, TrialMetrics& m, Eigen::Vector3d& xc_est) {
  for (std::size_t i = est_end + 1; i-- > 0;) {
    if (std::isfinite(log.rows[i].tc_est_s)) {
      m.t_c_est_s = log.rows[i].tc_est_s;
      break;
    }
  }
  bool have_xc = log.x_c_est_m.has_value();
  xc_est = have_xc ? *log.x_c_est_m : Eigen::Vector3d::Zero();
  for (std::size_t i = est_end + 1; i-- > 0;) {
    if (log.rows[i].xc_est_m.allFinite()) {
      xc_est = log.rows[i].xc_est_m;
      return true;
    }
  }
  return have_xc;
}

// The samples of the window W = [t_c, t_c + Delta t_poc) and what they sum to.
struct ImpactWindow {
  std::vector<double> fz;
  double f_max = 0.0, loi = 0.0, bti = 0.0, w_sum = 0.0;
  std::size_t w_n = 0;
  bool complete = false, locked = false, force_nan = false;
};

ImpactWindow impact_window(const TrialLog& log, std::size_t imp, double f_w, const MetricParams& params) {
  ImpactWindow w;
  const double dt = log.dt_s;
  const double t_end = log.rows[imp].t_s + params.t_poc_s;
  for (std::size_t i = imp; i < log.rows.size(); ++i) {
    const auto& r = log.rows[i];
    if (r.t_s >= t_end - 1e-9) {
      w.complete = true;
      break;
    }
    const double f = r.F_N.z();
    w.fz.push_back(f);
    if (std::isnan(f)) {
      w.force_nan = true;
    } else {
      w.f_max = std::max(w.f_max, std::abs(f));
      w.loi += std::abs(f - f_w) * dt;
    }
    if (!r.in_contact) w.bti += dt;
    if (std::isfinite(r.w_fd)) {
      w.w_sum += r.w_fd;
      ++w.w_n;
    }
    w.locked = w.locked || r.safety_locked;
  }
  return w;
}

// DRI from the window's first two impact peaks (they stand above the resting weight F_w).
void damping_ratio_index(const TrialLog& log, std::size_t imp, const ImpactWindow& w, double f_w,
                         const MetricParams& params, TrialMetrics& m) {
  const double delta = std::max({params.peak_min_N, params.peak_noise_sigmas * noise_sigma(log, imp), params.peak_rel * w.f_max});
  std::vector<ForcePeak> peaks;
  for (const auto& p : find_force_peaks(w.fz, delta)) {
    if (p.value_N >= f_w + delta) peaks.push_back(p);
  }
  if (!peaks.empty()) {
    m.f_peak1_N = peaks[0].value_N;
    m.t_peak1_s = log.rows[imp + peaks[0].index].t_s;
  }
  if (peaks.size() >= 2 && peaks[0].value_N > 0.0 && peaks[1].value_N > 0.0) {
    m.f_peak2_N = peaks[1].value_N;
    m.t_peak2_s = log.rows[imp + peaks[1].index].t_s;
    const double d = std::log(peaks[0].value_N / peaks[1].value_N);
    m.DRI = d / std::sqrt(4.0 * M_PI * M_PI + d * d);
  }
}

// The metrics of the contact at row imp: VME, x~, m_u, then the window's F_max, ADIM, BTI, LOI, DRI.
void contact_metrics(const TrialLog& log, std::size_t imp, bool have_xc, const Eigen::Vector3d& xc_est,
                     const MetricParams& params, TrialMetrics& m) {
  const auto& c = log.rows[imp];
  m.t_contact_s = c.t_s;
  const auto& pre = log.rows[imp > 0 ? imp - 1 : imp];
  if (std::isfinite(pre.m_u_kg)) m.m_u_impact_kg = pre.m_u_kg;
  const double vme = (pre.v_mps - pre.ball_v_mps).norm();
  if (std::isfinite(vme)) m.VME_mps = vme;
  const double speed = pre.ball_v_mps.norm();
  if (pre.normal.allFinite() && speed > 1e-9) {
    const double cosine = -pre.normal.normalized().dot(pre.ball_v_mps) / speed;
    m.normal_angle_deg = std::acos(std::clamp(cosine, -1.0, 1.0)) * 180.0 / M_PI;
  }
  if (have_xc && c.x_m.allFinite()) m.x_err_m = (c.x_m - xc_est).norm();

  const double f_w = log.ball_mass_kg * params.gravity_mps2;
  const ImpactWindow w = impact_window(log, imp, f_w, params);
  if (w.fz.size() > static_cast<std::size_t>(std::count_if(w.fz.begin(), w.fz.end(), [](double f) { return std::isnan(f); })))
    m.F_max_N = w.f_max;
  if (w.w_n > 0) m.ADIM = w.w_sum / static_cast<double>(w.w_n);
  const bool valid = w.complete && !w.locked && !log.safety_lock;
  if (valid) m.BTI_ms = w.bti * 1e3;
  if (valid && !w.force_nan) {
    m.LOI_Ns = w.loi;
    damping_ratio_index(log, imp, w, f_w, params, m);
  }
}

}  // namespace

std::optional<Eigen::Vector3d> estimate_error_before_impact(const TrialLog& log, double lead_s) {
  std::size_t contact = 0;
  while (contact < log.rows.size() && !log.rows[contact].in_contact) ++contact;
  if (contact == log.rows.size()) return std::nullopt;
  const double t = log.rows[contact].t_s - lead_s;
  for (std::size_t i = contact + 1; i-- > 0;) {
    const LogRow& r = log.rows[i];
    if (r.t_s > t + 1e-9) continue;
    if (!r.ball_est_m.allFinite()) return std::nullopt;
    return Eigen::Vector3d(r.ball_est_m - r.ball_x_m);
  }
  return std::nullopt;
}

TrialMetrics compute_metrics(const TrialLog& log, const MetricParams& params) {
  TrialMetrics m;
  m.safety_lock = log.safety_lock;
  m.lock_reason = log.lock_reason;
  m.t_c_est_s = log.t_c_est_s;
  if (log.rows.empty()) return m;
  joint_effort(log, m);
  const auto imp = impact_index(log, params);
  Eigen::Vector3d xc_est;
  const bool have_xc = catch_estimate(log, imp ? *imp : log.rows.size() - 1, m, xc_est);
  count_statuses(log, m);
  if (imp) contact_metrics(log, *imp, have_xc, xc_est, params, m);
  if (const auto e = estimate_error_before_impact(log, 0.1)) m.estimate_error_norm_m = e->norm();
  m.success = !log.safety_lock && resting_at_end(log, params);
  return m;
}

namespace {
// Success: the ball resting in the basket at the end. Over the last rest_time_s the ball never
// moves faster than rest_speed relative to the basket, its height above the basket varies by at
// most rest_gap_m, and it never loses the contact for two rows in a row. A contact lost for one
// row between two rows in contact is the contact solver's chatter of a resting ball (a flight of
// one 1 ms tick rises g dt^2 / 8 = 1.2 um), not a bounce; two rows in a row without contact are.
bool resting_at_end(const TrialLog& log, const MetricParams& params) {
  const auto& last = log.rows.back();
  double h_min = INFINITY, h_max = -INFINITY;
  for (std::size_t i = log.rows.size(); i-- > 0;) {
    const LogRow& r = log.rows[i];
    if (r.t_s < last.t_s - params.rest_time_s + 1e-9) break;
    if (!((r.ball_v_mps - r.v_mps).norm() < params.rest_speed_mps)) return false;
    if (!r.in_contact && (i == 0 || !log.rows[i - 1].in_contact)) return false;
    const double h = r.ball_x_m.z() - r.x_m.z();
    h_min = std::min(h_min, h);
    h_max = std::max(h_max, h);
  }
  return h_max - h_min <= params.rest_gap_m;
}
}  // namespace

}  // namespace imacatch::metrics
