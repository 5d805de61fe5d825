#include "imacatch/catcher/trial.hpp"

#include "imacatch/model/mujoco_robot_model.hpp"
#include "imacatch/catcher/object_sensor.hpp"
#include "trial_setup.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <random>

namespace imacatch::catcher {

const std::vector<std::string>& runnable_methods() { return known_methods(); }

namespace {

using Clock = std::chrono::steady_clock;

TickTiming timing_of(std::vector<double>& us) {
  TickTiming t;
  if (us.empty()) return t;
  std::sort(us.begin(), us.end());
  t.median_us = us[us.size() / 2];
  t.p99_us = us[std::min(us.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(us.size())))];
  t.max_us = us.back();
  return t;
}

double us_since(Clock::time_point t0) { return std::chrono::duration<double, std::micro>(Clock::now() - t0).count(); }

}  // namespace

TrialResult run_trial(const Scenario& sc) {
  const auto wall0 = Clock::now();
  TrialSetup setup = make_trial_setup(sc);
  sim::Testbed bed(setup.testbed);
  model::MujocoRobotModel model(bed.model()), scratch(bed.model());
  CatchingPipeline pipeline(setup.pipeline, model, &scratch);

  std::unique_ptr<DirectObjectSensor> direct;
  std::unique_ptr<EventObjectSensor> events;
  if (sc.perception.mode == "direct") {
    direct = std::make_unique<DirectObjectSensor>(setup.direct);
  } else {
    events = std::make_unique<EventObjectSensor>(make_event_sensor_config(sc, bed));
  }
  MeasurementChannel channel(sc.perception.latency_s, sc.perception.dropout, sc.seed);
  std::vector<ObjectMeasurement> fresh;
  fresh.reserve(4096);

  const double dt = bed.config().control_dt_s;
  const auto n_ticks = static_cast<std::size_t>(std::llround(sc.duration_s / dt));
  TrialResult result;
  result.release_position_m = setup.testbed.ball.position_m;
  result.release_velocity_mps = setup.testbed.ball.velocity_mps;
  metrics::TrialLog& log = result.log;
  log.dt_s = dt;
  log.ball_mass_kg = sc.ball.mass_kg;
  log.t_release_s = sc.ball.release_time_s;
  log.rows.reserve(n_ticks);
  std::vector<double> tick_us, perception_us;
  tick_us.reserve(n_ticks);
  perception_us.reserve(n_ticks);

  // The F/T reading as logged is tared while the robot is still, before the release (a lab
  // biases its sensor); the pipeline tares its own copy (pipeline.hpp).
  Eigen::Vector3d tare_sum = Eigen::Vector3d::Zero();
  int tare_n = 0;
  std::vector<Eigen::Vector3d> raw_force;
  raw_force.reserve(n_ticks);
  // Force-sensor transport delay (fault option).
  const auto ft_delay_ticks = static_cast<std::size_t>(std::llround(sc.ft_sensor.delay_s / dt));
  std::deque<Eigen::Vector3d> ft_line;
  bool prediction_frozen = false;

  for (std::size_t k = 0; k < n_ticks; ++k) {
    const sim::Measurements& m = bed.measure();
    const sim::Truth tr = bed.truth();

    // Sensors (the plant side): what the camera and tracker deliver this millisecond.
    fresh.clear();
    if (direct) {
      ObjectMeasurement om;
      if (direct->step(m.t_s, tr.ball_pos_m, om)) fresh.push_back(om);
    } else {
      const auto tp = Clock::now();
      events->step(m.t_s, tr.ball_pos_m, fresh);
      perception_us.push_back(us_since(tp));
    }
    for (const auto& om : fresh) channel.push(om);
    ft_line.push_back(m.force_world_N);
    const Eigen::Vector3d F_seen = ft_line.front();
    if (ft_line.size() > ft_delay_ticks) ft_line.pop_front();

    // The pipeline (what would run on the robot's real-time computer).
    const auto t0 = Clock::now();
    channel.deliver(m.t_s, pipeline);
    RobotInput in;
    in.t_s = m.t_s;
    in.q = m.q;
    in.dq = m.dq;
    in.force_world_N = F_seen;
    const control::Vec7 tau = pipeline.tick(in);
    tick_us.push_back(us_since(t0));
    const PipelineState& ps = pipeline.state();

    if (m.t_s < sc.ball.release_time_s || tare_n == 0) {
      tare_sum += m.force_world_N;
      ++tare_n;
    }
    metrics::LogRow row;
    row.t_s = tr.t_s;
    row.phase = ps.phase == PipelinePhase::POC ? metrics::Phase::POC : metrics::Phase::PRC;
    row.x_m = tr.catch_pos_m;
    row.v_mps = tr.catch_vel_mps.head<3>();
    row.xd_m = ps.reference.x_d;
    row.ball_x_m = tr.ball_pos_m;
    row.ball_v_mps = tr.ball_vel_mps;
    row.in_contact = tr.in_contact;
    if (!sc.method.empty() && sc.method != "HOLD") {
      row.Kp_z = ps.reference.K_p(2);
      row.Kd_z = row.Kp_z * control::kKdMax_N_per_m / control::kKpMax;  // eq:stiffness_scale
    }
    for (int j = 0; j < 7; ++j) {
      row.tau_Nm[static_cast<std::size_t>(j)] = m.tau_J[j];
      row.q_rad[static_cast<std::size_t>(j)] = m.q[j];
      row.tau_cmd_Nm[static_cast<std::size_t>(j)] = tau[j];
    }
    row.w_fd = ps.w_fd;
    row.m_u_kg = ps.m_u;
    if (ps.replanned) row.plan_status.set(planning::to_string(ps.plan_status));
    if (const control::HqpController* hqp = pipeline.controller()) {
      row.controller_status.set(control::to_string(ps.controller));
      row.box_limited = hqp->diagnostics().box_limited;
      row.torque_saturated = hqp->diagnostics().torque_saturated;
    }
    if (ps.has_estimate) row.ball_est_m = ps.ball_est_m;
    if (ps.has_prediction) {
      row.xc_est_m = ps.prediction.position;
      row.tc_est_s = ps.prediction.t_c;
    }
    row.measurement = ps.measurements_this_tick > 0;
    row.safety_locked = bed.safety().locked;
    raw_force.push_back(m.force_world_N);
    log.rows.push_back(row);
    // x~ and t_c: the estimate the robot acted on when POC started.
    if (!prediction_frozen && ps.phase == PipelinePhase::POC) {
      prediction_frozen = true;
      if (ps.has_prediction) {
        log.t_c_est_s = ps.prediction.t_c;
        log.x_c_est_m = ps.prediction.position;
      }
    }

    const sim::StepStatus status = bed.step(tau);
    if (status == sim::StepStatus::sim_error) {
      result.sim_error = bed.sim_error();
      break;
    }
  }
  const PipelineState& ps = pipeline.state();
  if (!prediction_frozen && ps.has_prediction) {
    log.t_c_est_s = ps.prediction.t_c;
    log.x_c_est_m = ps.prediction.position;
  }

  // Logged force: the tared reading (F_raw_N) and the interaction force (F_N) with the basket's
  // own inertia removed exactly as the pipeline's impact detector removes it (same payload mass,
  // same finite-difference acceleration of the measured catching-point velocity).
  const Eigen::Vector3d tare = tare_sum / std::max(tare_n, 1);
  control::ImpactDetectorConfig dc = setup.pipeline.impact;
  dc.force_threshold_N = 1e9;  // never fires: only the compensation is used
  control::ImpactDetector compensation(dc);
  compensation.tare(tare);
  for (std::size_t k = 0; k < log.rows.size(); ++k) {
    metrics::LogRow& r = log.rows[k];
    r.F_raw_N = raw_force[k] - tare;
    compensation.update(r.t_s, raw_force[k], r.v_mps);
    r.F_N = compensation.external_force();
  }
  log.safety_lock = bed.safety().locked;
  log.lock_reason = bed.safety().reason;
  log.t_lock_s = bed.safety().t_lock_s;
  result.safety_peaks = bed.safety_peaks();

  result.controller_tick = timing_of(tick_us);
  result.perception_tick = timing_of(perception_us);
  result.measurements = ps.measurements_total;
  result.measurements_rejected = pipeline.rejected_measurements();
  result.measurements_lost = channel.lost() + pipeline.dropped_measurements();
  result.plans = ps.plans;
  result.poc_by_force = ps.poc_by_force;
  result.t_poc_start_s = ps.t_poc_start_s;
  result.catch_height_m = ps.catch_height_m;
  result.events = events ? events->events() : 0;
  result.simulated_s = static_cast<double>(log.rows.size()) * dt;
  result.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  return result;
}

}  // namespace imacatch::catcher
