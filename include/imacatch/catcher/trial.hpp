#pragma once
// One catching trial on the MuJoCo testbed: the 1 kHz loop from t = 0 to the scenario's duration,
// logging one row per tick. The stages (perceive, estimate, plan, detect impact, post-catch,
// control) plug in here as their blocks land; today the robot holds its start pose (HOLD).
#include "imacatch/catcher/scenario.hpp"
#include "imacatch/metrics/trial_log.hpp"

#include <string>
#include <vector>

namespace imacatch::catcher {

struct TickTiming {
  double median_us = 0.0;
  double p99_us = 0.0;
  double max_us = 0.0;
};

struct TrialResult {
  metrics::TrialLog log;
  std::string sim_error;       // non-empty when the physics failed (bad accelerations): trial failed
  TickTiming controller_tick;  // compute time of the controller per 1 kHz tick
  double wall_s = 0.0;         // whole trial (simulation + control + logging)
  double simulated_s = 0.0;
};

// Runs the scenario with its method. Throws ScenarioError for a method the project cannot run yet.
TrialResult run_trial(const Scenario& scenario);

// Methods run_trial can execute today.
const std::vector<std::string>& runnable_methods();

}  // namespace imacatch::catcher
