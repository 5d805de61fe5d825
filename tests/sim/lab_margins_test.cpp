// Margins, not knife edges (issue 13): on the drop-1d scenario as configured (short trial, direct
// perception), every safety signal of the VM methods must stay more than 10 % away from its
// threshold, so that no lock/no-lock outcome depends on a few percent of an unpublished number
// (observer gain, reflex thresholds); and the outcome must not change with the observer gain at
// x0.75 / x1.25 or the Cartesian reflex threshold at x0.75 / x1.25 (the keys of the contract).
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "imacatch/experiment/scenario.hpp"
#include "imacatch/experiment/trial.hpp"
#include "test_paths.hpp"

namespace {

using imacatch::experiment::Overrides;

imacatch::experiment::TrialResult run(const std::string& method, Overrides extra = {}) {
  Overrides ov{{"method", method}, {"perception.mode", "direct"}, {"duration_s", "0.7"}};
  ov.insert(ov.end(), extra.begin(), extra.end());
  const auto sc = imacatch::experiment::load_scenario((imacatch::test::config_dir() / "drop-1d.yaml").string(), ov);
  return imacatch::experiment::run_trial(sc);
}

void expect_clear_of_threshold(double ratio, const char* what, const std::string& method) {
  EXPECT_TRUE(ratio < 0.9 || ratio > 1.1) << method << ": " << what << " at " << ratio << " of its threshold";
}

TEST(LabMargins, VmOutcomesSitClearOfEveryThreshold) {
  for (const char* method : {"VM-VIC", "VM-KH"}) {
    const auto r = run(method);
    const auto& p = r.safety_peaks;
    std::printf("%s: lock %d (%s); peaks/threshold: Cartesian force %.2f (%.1f N), joint torque %.2f (joint %d), joint "
                "velocity %.2f, link torque %.2f\n",
                method, r.log.safety_lock ? 1 : 0, r.log.lock_reason.c_str(), p.cartesian_force_ratio, p.cartesian_force_N,
                p.joint_torque_ratio, p.joint_torque_joint, p.joint_velocity_ratio, p.link_torque_ratio);
    EXPECT_FALSE(r.log.safety_lock) << method << ": " << r.log.lock_reason;
    expect_clear_of_threshold(p.cartesian_force_ratio, "Cartesian reflex", method);
    expect_clear_of_threshold(p.cartesian_torque_ratio, "Cartesian torque reflex", method);
    expect_clear_of_threshold(p.joint_torque_ratio, "joint reflex", method);
    expect_clear_of_threshold(p.joint_velocity_ratio, "joint velocity", method);
    expect_clear_of_threshold(p.link_torque_ratio, "link-side torque", method);
  }
}

TEST(LabMargins, VmVicOutcomeUnchangedOverObserverGainAndReflexThreshold) {
  const auto nominal = run("VM-VIC");
  for (const auto& [key, value] : Overrides{{"testbed.observer_gain_per_s", "75"},
                                            {"testbed.observer_gain_per_s", "125"},
                                            {"testbed.reflex_force_N", "15"},
                                            {"testbed.reflex_force_N", "25"}}) {
    const auto r = run("VM-VIC", {{key, value}});
    EXPECT_EQ(r.log.safety_lock, nominal.log.safety_lock) << key << "=" << value << ": " << r.log.lock_reason;
    // The observer's estimate scales with its gain only through its bandwidth: with the compliant
    // contact (a ~50 ms pulse) it follows the force, so the peak moves by much less than the gain.
    if (key == "testbed.observer_gain_per_s") {
      EXPECT_NEAR(r.safety_peaks.cartesian_force_N, nominal.safety_peaks.cartesian_force_N,
                  0.25 * nominal.safety_peaks.cartesian_force_N)
          << value;
    }
  }
}

}  // namespace
