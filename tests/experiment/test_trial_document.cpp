// The trial's metrics.json document built by the library (experiment/trial_document.hpp): the
// contract's keys, the run's identity, and metrics recomputed independently from the in-memory
// log (F_max over the window W, VME at the row before contact) within the CSV's rounding.
#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "imacatch/experiment/sweep.hpp"
#include "imacatch/experiment/trial_document.hpp"
#include "test_paths.hpp"

namespace {

using namespace imacatch;

TEST(TrialDocument, HasTheContractKeysAndIndependentlyRecomputedMetrics) {
  const experiment::Scenario sc = experiment::load_scenario(
      (test::config_dir() / "drop-1d.yaml").string(),
      {{"method", "VM-KH"}, {"duration_s", "0.75"}, {"perception.mode", "direct"}, {"seed", "11"}});
  const experiment::TrialResult r = experiment::run_trial(sc);
  ASSERT_TRUE(r.sim_error.empty()) << r.sim_error;
  std::string csv;
  const metrics::TrialMetrics m = experiment::trial_metrics(r, sc, &csv);
  const nlohmann::json j = experiment::trial_document(r, sc, m);

  for (const char* k : {"success", "safety_lock", "lock_reason", "LOI_Ns", "DRI", "BTI_ms", "F_max_N", "VME_mps", "x_err_m",
                        "ADIM", "tau_max_Nm", "tau_rms_sum_Nm", "t_contact_s", "t_c_est_s", "DRI_peaks", "m_u_impact_kg",
                        "torque_saturated", "box_limited", "plan_status_counts", "controller_status_counts", "scenario",
                        "method", "seed", "simulated_s", "safety_margins", "timing"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["method"], "VM-KH");
  EXPECT_EQ(j["seed"], 11);
  EXPECT_NEAR(j["simulated_s"].get<double>(), 0.75, 1e-9);
  EXPECT_EQ(csv.substr(0, 5), "t_s,p");

  // Independent: the first row in contact, F_max over [t_c, t_c + t_poc), VME just before.
  const auto& rows = r.log.rows;
  std::size_t c = 0;
  while (c < rows.size() && !rows[c].in_contact) ++c;
  ASSERT_LT(c, rows.size());
  ASSERT_TRUE(j["t_contact_s"].is_number());
  const double t_contact = j["t_contact_s"].get<double>();
  EXPECT_NEAR(t_contact, rows[c].t_s, 0.01);  // F_th detection vs geometric contact
  double f_max = 0.0;
  std::size_t k0 = 0;
  while (k0 < rows.size() && rows[k0].t_s < t_contact - 1e-9) ++k0;
  for (std::size_t k = k0; k < rows.size() && rows[k].t_s < t_contact + sc.poc.t_poc_s - 1e-9; ++k)
    f_max = std::max(f_max, std::abs(rows[k].F_N.z()));
  EXPECT_NEAR(j["F_max_N"].get<double>(), f_max, 1e-6 * std::max(1.0, f_max));
  const auto& pre = rows[k0 - 1];
  EXPECT_NEAR(j["VME_mps"].get<double>(), (pre.v_mps - pre.ball_v_mps).norm(), 1e-6);
  EXPECT_EQ(j["success"].get<bool>(), m.success);
}

// A sweep's trials.csv carries each trial's margins: reflex_ratio_max is the largest of the three
// reflex signals of metrics.json's safety_margins, safety_ratio_max the largest of all seven.
TEST(TrialDocument, SweepRecordsTheLargestReflexAndSafetyRatios) {
  const std::string path = (test::config_dir() / "drop-1d.yaml").string();
  const experiment::Overrides ov{{"method", "VM-KH"}, {"perception.mode", "direct"}};
  const experiment::SweepTrial t = experiment::run_sweep_trial(path, ov, 5, 2);  // seed 7
  experiment::Overrides ov7 = ov;
  ov7.emplace_back("seed", "7");
  const experiment::Scenario sc = experiment::load_scenario(path, ov7);
  const experiment::TrialResult r = experiment::run_trial(sc);
  const nlohmann::json j = experiment::trial_document(r, sc, experiment::trial_metrics(r, sc))["safety_margins"];
  const double reflex = std::max({j["cartesian_force_ratio"].get<double>(), j["cartesian_torque_ratio"].get<double>(),
                                  j["joint_torque_ratio"].get<double>()});
  double all = reflex;
  for (const char* k : {"joint_velocity_ratio", "link_torque_ratio", "ee_speed_ratio", "ee_angular_speed_ratio"})
    all = std::max(all, j[k].get<double>());
  ASSERT_TRUE(t.record.values.at("reflex_ratio_max").has_value());
  EXPECT_EQ(*t.record.values.at("reflex_ratio_max"), reflex);
  EXPECT_EQ(*t.record.values.at("safety_ratio_max"), all);
  // VM-KH: reflexes far from their thresholds (README: 0.28-0.40), the joint velocity closest
  // (0.84 of its limit).
  EXPECT_GT(reflex, 0.1);
  EXPECT_LT(reflex, 0.6);
  EXPECT_GT(all, 0.7);
  EXPECT_EQ(all, j["joint_velocity_ratio"].get<double>());
}

}  // namespace
