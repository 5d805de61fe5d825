#include "imacatch/experiment/sweep.hpp"

#include "imacatch/experiment/trial.hpp"
#include "imacatch/experiment/trial_document.hpp"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <thread>
#include <vector>

namespace imacatch::experiment {

Scenario sweep_scenario(const std::string& path, const Overrides& base, std::int64_t seed0, std::int64_t k) {
  Overrides ov = base;
  ov.emplace_back("seed", std::to_string(seed0 + k));
  return load_scenario(path, ov);
}

namespace {

// The margins behind a trial's lock / no-lock outcome: the largest reflex signal (Cartesian force
// or torque, joint external torque) over its threshold, and the largest of every safety signal
// (reflexes, joint velocity, link torque, EE speeds) over its limit; 1 = at the limit.
void record_safety_margins(const sim::SafetyPeaks& p, metrics::TrialRecord& record) {
  const double reflex = std::max({p.cartesian_force_ratio, p.cartesian_torque_ratio, p.joint_torque_ratio});
  record.values["reflex_ratio_max"] = reflex;
  record.values["safety_ratio_max"] =
      std::max({reflex, p.joint_velocity_ratio, p.link_torque_ratio, p.ee_speed_ratio, p.ee_angular_speed_ratio});
}

}  // namespace

SweepTrial run_sweep_trial(const std::string& path, const Overrides& base, std::int64_t seed0, std::int64_t k) {
  const auto seed = static_cast<std::uint64_t>(seed0 + k);
  SweepTrial out;
  try {
    const Scenario sc = sweep_scenario(path, base, seed0, k);
    const TrialResult r = run_trial(sc);
    out.record = metrics::TrialRecord::from(k, seed, trial_metrics(r, sc), r.sim_error);
    record_safety_margins(r.safety_peaks, out.record);
    out.wall_s = r.wall_s;
    out.tick_median_us = r.controller_tick.median_us;
    out.tick_max_us = r.controller_tick.max_us;
  } catch (const std::exception& e) {
    out.record = metrics::TrialRecord::from(k, seed, metrics::TrialMetrics{}, std::string("exception: ") + e.what());
  }
  return out;
}

unsigned default_jobs() { return std::max(1u, std::thread::hardware_concurrency()); }

void parallel_for(std::size_t n, unsigned jobs, const std::function<void(std::size_t)>& fn,
                  const std::function<void(std::size_t, std::size_t)>& on_done) {
  if (n == 0) return;
  std::atomic<std::size_t> next{0};
  std::mutex mu;
  std::size_t done = 0;
  auto worker = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < n;) {
      fn(i);
      const std::lock_guard<std::mutex> lock(mu);
      ++done;
      if (on_done) on_done(done, n);
    }
  };
  const auto threads = static_cast<std::size_t>(std::max(1u, jobs));
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < std::min(threads, n); ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
}

}  // namespace imacatch::experiment
