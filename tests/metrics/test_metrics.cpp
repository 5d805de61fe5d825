// Metrics against hand-computed values on synthetic logs with known contacts and forces.
#include "imacatch/metrics/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

using namespace imacatch::metrics;

namespace {
// 1 kHz log of 0.5 s: contact from 100 ms; the ball loses contact for 10 ms at 150..159 ms and
// for 5 ms at 200..204 ms; F_z = 8 N during 100..109 ms, otherwise the ball weight while in contact.
TrialLog two_bounce_log() {
  TrialLog log;
  log.dt_s = 0.001;
  log.ball_mass_kg = 0.1;
  log.t_release_s = 0.0;
  for (int k = 0; k < 500; ++k) {
    LogRow r;
    r.t_s = k * 0.001;
    const bool contact = k >= 100 && !(k >= 150 && k < 160) && !(k >= 200 && k < 205);
    r.in_contact = contact;
    r.F_N.z() = contact ? (k < 110 ? 8.0 : 0.981) : 0.0;
    r.ball_v_mps.z() = k < 100 ? -2.0 : 0.0;
    r.v_mps.z() = k < 100 ? -0.6 : 0.0;
    for (int j = 0; j < 7; ++j) r.tau_Nm[j] = (j == 3) ? -20.0 : 1.0;
    if (k == 300) r.tau_Nm[4] = 11.5;
    log.rows.push_back(r);
  }
  return log;
}
}  // namespace

TEST(Metrics, ImpactIsFirstContact) {
  const TrialLog log = two_bounce_log();
  const auto idx = impact_index(log, {});
  ASSERT_TRUE(idx.has_value());
  EXPECT_EQ(*idx, 100u);
}

TEST(Metrics, HandComputedValues) {
  const TrialLog log = two_bounce_log();
  const TrialMetrics m = compute_metrics(log, {});
  ASSERT_TRUE(m.t_contact_s && m.F_max_N && m.LOI_Ns && m.BTI_ms && m.VME_mps && m.tau_max_Nm && m.tau_rms_sum_Nm);
  EXPECT_NEAR(*m.t_contact_s, 0.100, 1e-12);
  EXPECT_NEAR(*m.F_max_N, 8.0, 1e-12);
  // Window 100..299 ms: 10 ticks at |8 − 0.981|, 15 ticks without contact at |0 − 0.981|, the rest 0.
  EXPECT_NEAR(*m.LOI_Ns, (10 * (8.0 - 0.981) + 15 * 0.981) * 1e-3, 1e-9);
  EXPECT_NEAR(*m.BTI_ms, 15.0, 1e-9);
  EXPECT_NEAR(*m.VME_mps, 1.4, 1e-12);  // tick 99, before the contact: |-0.6 - (-2.0)|
  EXPECT_NEAR(*m.tau_max_Nm, 20.0, 1e-12);
  // RMS: joint 4 = 20, joints 1,2,3,6,7 = 1, joint 5 = sqrt((499 + 11.5²)/500).
  const double rms5 = std::sqrt((499.0 + 11.5 * 11.5) / 500.0);
  EXPECT_NEAR(*m.tau_rms_sum_Nm, 20.0 + 5.0 + rms5, 1e-9);
  EXPECT_TRUE(m.success);  // in contact at the end, at rest relative to the basket
  EXPECT_FALSE(m.DRI.has_value());
  EXPECT_FALSE(m.x_err_m.has_value());  // no estimated catch point in the log
}

TEST(Metrics, VelocityMatchingErrorAtImpact) {
  TrialLog log = two_bounce_log();
  log.rows[99].ball_v_mps = Eigen::Vector3d(0, 0, -2.4);  // the tick before the contact
  log.rows[99].v_mps = Eigen::Vector3d(0.3, 0, -1.0);
  log.rows[100].ball_v_mps = Eigen::Vector3d(0, 0, -1.0);  // already braking: must not be used
  log.x_c_est_m = Eigen::Vector3d(0.0, 0.0, 0.35);
  log.rows[100].x_m = Eigen::Vector3d(0.0, 0.03, 0.39);
  const TrialMetrics m = compute_metrics(log, {});
  EXPECT_NEAR(*m.VME_mps, std::sqrt(0.09 + 1.96), 1e-12);
  EXPECT_NEAR(*m.x_err_m, 0.05, 1e-12);
}

TEST(Metrics, SafetyLockVoidsLoiAndSuccess) {
  TrialLog log = two_bounce_log();
  log.safety_lock = true;
  log.lock_reason = "joint_reflex: joint 5";
  for (std::size_t k = 120; k < log.rows.size(); ++k) log.rows[k].safety_locked = true;
  const TrialMetrics m = compute_metrics(log, {});
  EXPECT_FALSE(m.success);
  EXPECT_TRUE(m.safety_lock);
  EXPECT_EQ(m.lock_reason, "joint_reflex: joint 5");
  EXPECT_FALSE(m.LOI_Ns.has_value());
  EXPECT_FALSE(m.BTI_ms.has_value());
  EXPECT_TRUE(m.F_max_N.has_value());
}

TEST(Metrics, NoContactNoImpactMetrics) {
  TrialLog log = two_bounce_log();
  for (auto& r : log.rows) {
    r.in_contact = false;
    r.F_N.setZero();
  }
  const TrialMetrics m = compute_metrics(log, {});
  EXPECT_FALSE(m.t_contact_s.has_value());
  EXPECT_FALSE(m.F_max_N.has_value());
  EXPECT_FALSE(m.success);
}

TEST(Metrics, WindowCutByEndOfLogLeavesLoiEmpty) {
  TrialLog log = two_bounce_log();
  log.rows.resize(200);  // the log ends 100 ms after the impact: Δt_poc = 0.2 s not covered
  const TrialMetrics m = compute_metrics(log, {});
  EXPECT_FALSE(m.LOI_Ns.has_value());
}

TEST(Metrics, PeakDetectorHysteresis) {
  const std::vector<double> f = {0, 1, 5, 3, 4, 0, 0.2, 0.1, 2, 1};
  const auto p = find_force_peaks(f, 0.5);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].index, 2u);
  EXPECT_EQ(p[0].value_N, 5.0);
  EXPECT_EQ(p[1].index, 4u);
  EXPECT_EQ(p[2].index, 8u);
  // A larger hysteresis merges the 5/4 pair and drops the last maximum (never left by 1.5).
  const auto q = find_force_peaks(f, 1.5);
  ASSERT_EQ(q.size(), 1u);
  EXPECT_EQ(q[0].index, 2u);
}

namespace {
// Two impact peaks on a noisy force: 8 N at tick 102 and 4 N at tick 140 (triangles), the ball
// airborne at 0 N from 106 to 130, then resting at F_w. Noise ±0.15 N alternating on every tick
// except the two peak ticks.
TrialLog two_peak_log() {
  TrialLog log = two_bounce_log();
  const double fw = 0.981;
  for (int k = 0; k < 500; ++k) {
    auto& r = log.rows[k];
    double f = 0.0;
    bool contact = k >= 100;
    if (k >= 100 && k <= 105) f = 8.0 - 2.0 * std::abs(k - 102);    // 4,6,8,6,4,2
    else if (k > 105 && k < 131) { f = 0.0; contact = false; }
    else if (k >= 131 && k <= 149) f = std::max(fw, 4.0 - 0.4 * std::abs(k - 140));
    else if (k > 149) f = fw;
    const double noise = (k == 102 || k == 140) ? 0.0 : ((k % 2) ? 0.15 : -0.15);
    r.F_N.z() = f + noise;
    r.in_contact = contact;
    r.w_fd = (k >= 100 && k < 300) ? 2.2 + 0.001 * (k - 100) : 5.0;
    r.xc_est_m = Eigen::Vector3d(0.0, 0.0, k <= 100 ? 0.35 : 0.30);
    r.tc_est_s = 0.1 + 0.0001 * k;
  }
  log.rows[100].x_m = Eigen::Vector3d(0.0, 0.0, 0.39);
  return log;
}
}  // namespace

TEST(Metrics, DriFromFirstTwoPeaksOnNoisyForce) {
  const TrialMetrics m = compute_metrics(two_peak_log(), {});
  ASSERT_TRUE(m.DRI && m.f_peak1_N && m.f_peak2_N);
  EXPECT_EQ(*m.f_peak1_N, 8.0);
  EXPECT_EQ(*m.f_peak2_N, 4.0);
  EXPECT_NEAR(*m.t_peak1_s, 0.102, 1e-12);
  EXPECT_NEAR(*m.t_peak2_s, 0.140, 1e-12);
  const double delta = std::log(2.0);
  EXPECT_NEAR(*m.DRI, 1.0 / std::sqrt(1.0 + std::pow(2.0 * M_PI / delta, 2.0)), 1e-12);  // 0.1096
  EXPECT_NEAR(*m.BTI_ms, 25.0, 1e-9);   // ticks 106..130 without contact
  EXPECT_NEAR(*m.F_max_N, 8.0, 1e-12);
  // ADIM: mean of w_fd over the window 100..299 ms = 2.2 + 0.001 * 99.5.
  ASSERT_TRUE(m.ADIM);
  EXPECT_NEAR(*m.ADIM, 2.2995, 1e-12);
  // x̃ against the last estimate logged at or before the impact row (0.35), not the later 0.30.
  ASSERT_TRUE(m.x_err_m && m.t_c_est_s);
  EXPECT_NEAR(*m.x_err_m, 0.04, 1e-12);
  EXPECT_NEAR(*m.t_c_est_s, 0.11, 1e-12);
}

TEST(Metrics, NoiseAfterASinglePeakGivesNoDri) {
  TrialLog log = two_peak_log();
  for (int k = 106; k < 500; ++k) {
    log.rows[k].F_N.z() = 0.981 + ((k % 3) ? 0.3 : -0.3);  // ±0.3 N noise around the weight
    log.rows[k].in_contact = true;
  }
  // 0.1 N noise before the impact: σ estimate from differences raises the hysteresis too.
  for (int k = 0; k < 100; ++k) log.rows[k].F_N.z() = (k % 2) ? 0.1 : -0.1;
  const TrialMetrics m = compute_metrics(log, {});
  ASSERT_TRUE(m.f_peak1_N);
  EXPECT_EQ(*m.f_peak1_N, 8.0);
  EXPECT_FALSE(m.DRI.has_value());
  EXPECT_FALSE(m.f_peak2_N.has_value());
  EXPECT_NEAR(*m.BTI_ms, 0.0, 1e-12);
}

TEST(Metrics, HigherSecondPeakGivesNegativeDri) {
  TrialLog log = two_peak_log();
  log.rows[140].F_N.z() = 16.0;
  const TrialMetrics m = compute_metrics(log, {});
  ASSERT_TRUE(m.DRI);
  const double d = std::log(0.5);
  EXPECT_NEAR(*m.DRI, d / std::sqrt(4 * M_PI * M_PI + d * d), 1e-12);
  EXPECT_LT(*m.DRI, 0.0);
}

TEST(Metrics, PerJointTorquesAndBouncingAtTheEndIsNoSuccess) {
  TrialLog log = two_bounce_log();
  const TrialMetrics m0 = compute_metrics(log, {});
  ASSERT_TRUE(m0.tau_max_joint_Nm && m0.tau_rms_joint_Nm);
  EXPECT_EQ((*m0.tau_max_joint_Nm)[3], 20.0);
  EXPECT_EQ((*m0.tau_max_joint_Nm)[4], 11.5);
  EXPECT_EQ((*m0.tau_max_joint_Nm)[0], 1.0);
  EXPECT_NEAR((*m0.tau_rms_joint_Nm)[4], std::sqrt((499.0 + 11.5 * 11.5) / 500.0), 1e-12);
  // Release at 0.301 s: the 11.5 Nm sample at 300 ms no longer counts.
  log.t_release_s = 0.301;
  const TrialMetrics m1 = compute_metrics(log, {});
  EXPECT_EQ((*m1.tau_max_joint_Nm)[4], 1.0);
  EXPECT_TRUE(compute_metrics(log, {}).success);
  // In contact on the last row but airborne 20 ms before the end (a 5 mm hop, ballistic speed
  // 0.3 m/s): not resting.
  TrialLog hop = log;
  for (int k = 470; k < 480; ++k) {
    hop.rows[k].in_contact = false;
    hop.rows[k].ball_x_m.z() = 0.005;
    hop.rows[k].ball_v_mps.z() = k < 475 ? 0.3 : -0.3;
  }
  EXPECT_FALSE(compute_metrics(hop, {}).success);
  // The same rows with the flag lost for single ticks and 2 um of lift at rest (a stiff contact's
  // micro-chatter): still resting.
  TrialLog chatter = log;
  for (int k = 460; k < 500; k += 7) {
    chatter.rows[k].in_contact = false;
    chatter.rows[k].ball_x_m.z() = 2e-6;
    chatter.rows[k].ball_v_mps.z() = 1e-3;
  }
  EXPECT_TRUE(compute_metrics(chatter, {}).success);
  // Resting on most rows but the ball drifting out by more than rest_gap_m: not resting.
  TrialLog drift = log;
  for (int k = 450; k < 500; ++k) drift.rows[k].ball_x_m.z() = 4e-5 * (k - 450);
  EXPECT_FALSE(compute_metrics(drift, {}).success);
}

TEST(Metrics, OneRowContactChatterOfARestingBallIsStillASuccess) {
  // A resting ball whose contact drops for one row every 7 ms (as MuJoCo's solver does when the
  // gap hovers at a micrometre), the last row included: caught.
  TrialLog log = two_bounce_log();
  for (int k = 450; k < 500; k += 7) log.rows[static_cast<std::size_t>(k)].in_contact = false;
  log.rows.back().in_contact = false;
  EXPECT_TRUE(compute_metrics(log, {}).success);
  // Two rows in a row without contact are a flight (a bounce): not resting.
  log.rows[480].in_contact = false;
  log.rows[481].in_contact = false;
  EXPECT_FALSE(compute_metrics(log, {}).success);
}

TEST(TrialLog, CsvHasContractColumnsAndEmptyForNan) {
  TrialLog log = two_bounce_log();
  log.rows.resize(2);
  std::ostringstream os;
  write_csv(log, os);
  const std::string s = os.str();
  const std::string header = s.substr(0, s.find('\n'));
  for (const char* col : {"t_s", "phase", "x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps", "xd_m", "yd_m", "zd_m",
                          "ball_x_m", "ball_y_m", "ball_z_m", "ball_vx_mps", "ball_vy_mps", "ball_vz_mps", "Fx_N",
                          "Fy_N", "Fz_N", "in_contact", "Kp_z", "tau1_Nm", "tau7_Nm", "w_fd"}) {
    EXPECT_NE(header.find(col), std::string::npos) << col;
  }
  // Row 1: t = 0.001, PRC, ..., Kp_z empty.
  const std::string row1 = s.substr(s.find('\n') + 1, s.find('\n', s.find('\n') + 1) - s.find('\n') - 1);
  EXPECT_EQ(row1.substr(0, 6), "0,PRC,");
  EXPECT_NE(row1.find(",0,,1,"), std::string::npos) << row1;  // in_contact 0, Kp_z empty, tau1 = 1
}

TEST(Metrics, NormalAngleAndEstimateErrorBeforeTheImpact) {
  TrialLog log = two_bounce_log();
  EXPECT_FALSE(compute_metrics(log, {}).normal_angle_deg.has_value());  // no normal columns
  EXPECT_FALSE(compute_metrics(log, {}).estimate_error_norm_m.has_value());  // no estimate
  // Tick 99: the ball comes in 30 degrees off the vertical in the y-z plane; the basket is tilted
  // 10 degrees towards it about x.
  const double a = 30.0 * M_PI / 180.0, b = 10.0 * M_PI / 180.0;
  log.rows[99].ball_v_mps = 2.0 * Eigen::Vector3d(0.0, std::sin(a), -std::cos(a));
  log.rows[99].normal = Eigen::Vector3d(0.0, -std::sin(b), std::cos(b));
  // The estimate 100 ms before the impact (tick 0), 3-4-0 mm off the truth.
  log.rows[0].ball_x_m = Eigen::Vector3d(0.4, -1.0, 0.5);
  log.rows[0].ball_est_m = log.rows[0].ball_x_m + Eigen::Vector3d(0.003, -0.004, 0.0);
  const TrialMetrics m = compute_metrics(log, {});
  ASSERT_TRUE(m.normal_angle_deg && m.estimate_error_norm_m);
  EXPECT_NEAR(*m.normal_angle_deg, 20.0, 1e-9);
  EXPECT_NEAR(*m.estimate_error_norm_m, 0.005, 1e-12);
  const auto e = estimate_error_before_impact(log, 0.1);
  ASSERT_TRUE(e.has_value());
  EXPECT_NEAR(e->y(), -0.004, 1e-12);
  EXPECT_FALSE(estimate_error_before_impact(log, 0.2).has_value());  // before the log starts
}
