#include "imacatch/catcher/trial.hpp"

#include "imacatch/control/joint_impedance.hpp"
#include "imacatch/control/mujoco_robot_model.hpp"
#include "imacatch/sim/testbed.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace imacatch::catcher {

const std::vector<std::string>& runnable_methods() {
  static const std::vector<std::string> m{"HOLD"};
  return m;
}

namespace {

using Clock = std::chrono::steady_clock;
using sim::Vec7;

sim::TestbedConfig testbed_config(const Scenario& sc) {
  sim::TestbedConfig cfg;
  if (sc.q0_rad) cfg.q0 = *sc.q0_rad;
  cfg.ball.mass_kg = sc.ball.mass_kg;
  cfg.ball.radius_m = sc.ball.radius_m;
  cfg.ball.restitution = sc.ball.restitution;
  cfg.ball.position_m = sc.ball.release_position_m;
  cfg.ball.velocity_mps = sc.ball.release_velocity_mps;
  cfg.ball.release_time_s = sc.ball.release_time_s;
  cfg.ft.noise_force_N = sc.ft_sensor.noise_force_N;
  cfg.ft.noise_torque_Nm = sc.ft_sensor.noise_torque_Nm;
  cfg.ft.bandwidth_hz = sc.ft_sensor.bandwidth_hz;
  cfg.ft.seed = sc.seed;
  cfg.safety.enabled = sc.safety_enabled;
  if (sc.ball.release_over_basket) {
    // Release straight over the basket: read where the catching point starts.
    const sim::Testbed probe(cfg);
    cfg.ball.position_m.head<2>() = probe.truth().catch_pos_m.head<2>();
  }
  return cfg;
}

TickTiming timing_of(std::vector<double>& us) {
  TickTiming t;
  if (us.empty()) return t;
  std::sort(us.begin(), us.end());
  t.median_us = us[us.size() / 2];
  t.p99_us = us[std::min(us.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(us.size())))];
  t.max_us = us.back();
  return t;
}

}  // namespace

TrialResult run_trial(const Scenario& sc) {
  if (std::find(runnable_methods().begin(), runnable_methods().end(), sc.method) == runnable_methods().end()) {
    throw ScenarioError(sc.source_file + ": method: '" + sc.method +
                        "' cannot run yet: the planners (issue 5), the HQP controller (issue 4) and the post-catch "
                        "phase (issue 6) are not implemented; runnable today: HOLD");
  }
  const auto wall0 = Clock::now();
  sim::Testbed bed(testbed_config(sc));
  control::MujocoRobotModel model(bed.model());
  control::JointImpedance impedance{control::JointImpedanceConfig{}};

  const double dt = bed.config().control_dt_s;
  const auto n_ticks = static_cast<std::size_t>(std::llround(sc.duration_s / dt));
  TrialResult result;
  metrics::TrialLog& log = result.log;
  log.dt_s = dt;
  log.ball_mass_kg = sc.ball.mass_kg;
  log.t_release_s = sc.ball.release_time_s;
  log.rows.reserve(n_ticks);
  std::vector<double> tick_us;
  tick_us.reserve(n_ticks);

  // HOLD: the reference is the start configuration, at rest.
  const Vec7 q_star = bed.measure().q;
  const Vec7 dq_star = Vec7::Zero();
  const Eigen::Vector3d x_start = bed.truth().catch_pos_m;

  // The F/T sensor is biased (tared) while the robot is still, before the release, as in a lab.
  Eigen::Vector3d tare_sum = Eigen::Vector3d::Zero();
  int tare_n = 0;
  std::vector<Eigen::Vector3d> raw_force;
  raw_force.reserve(n_ticks);
  bool impact_detected = false;

  for (std::size_t k = 0; k < n_ticks; ++k) {
    const sim::Measurements& m = bed.measure();
    const sim::Truth tr = bed.truth();

    const auto t0 = Clock::now();
    model.update(m.q, m.dq);
    const Vec7 tau = impedance.compute(model, m.q, m.dq, q_star, dq_star);
    tick_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());

    if (m.t_s < sc.ball.release_time_s || tare_n == 0) {
      tare_sum += m.force_world_N;
      ++tare_n;
    }
    const Eigen::Vector3d tare = tare_sum / tare_n;
    if (!impact_detected && m.t_s >= sc.ball.release_time_s &&
        (m.force_world_N - tare).norm() > sc.poc.force_threshold_N) {
      impact_detected = true;  // eq. F_th: the post-catch phase starts here
    }

    metrics::LogRow row;
    row.t_s = tr.t_s;
    row.phase = impact_detected ? metrics::Phase::POC : metrics::Phase::PRC;
    row.x_m = tr.catch_pos_m;
    row.v_mps = tr.catch_vel_mps.head<3>();
    row.xd_m = x_start;
    row.ball_x_m = tr.ball_pos_m;
    row.ball_v_mps = tr.ball_vel_mps;
    row.in_contact = tr.in_contact;
    for (int j = 0; j < 7; ++j) {
      row.tau_Nm[j] = m.tau_J[j];
      row.q_rad[j] = m.q[j];
      row.tau_cmd_Nm[j] = tau[j];
    }
    row.safety_locked = bed.safety().locked;
    raw_force.push_back(m.force_world_N);
    log.rows.push_back(row);

    const sim::StepStatus status = bed.step(tau);
    if (status == sim::StepStatus::sim_error) {
      result.sim_error = bed.sim_error();
      break;
    }
  }

  const Eigen::Vector3d tare = tare_sum / std::max(tare_n, 1);
  for (std::size_t k = 0; k < log.rows.size(); ++k) log.rows[k].F_N = raw_force[k] - tare;
  log.safety_lock = bed.safety().locked;
  log.lock_reason = bed.safety().reason;
  log.t_lock_s = bed.safety().t_lock_s;

  result.controller_tick = timing_of(tick_us);
  result.simulated_s = static_cast<double>(log.rows.size()) * dt;
  result.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  return result;
}

}  // namespace imacatch::catcher
