#include "imacatch/experiment/trial.hpp"

#include "imacatch/model/mujoco_robot_model.hpp"
#include "imacatch/experiment/object_sensor.hpp"
#include "imacatch/experiment/trial_setup.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <random>

namespace imacatch::experiment {

using namespace imacatch::catcher;  // the real-time pipeline this harness drives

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


// One trial's objects and buffers; run_trial calls its steps in order each millisecond.
class TrialLoop {
public:
  explicit TrialLoop(const Scenario& sc);
  std::size_t ticks() const { return n_ticks_; }
  const sim::Measurements& measure() { return bed_.measure(); }
  sim::Truth truth() const { return bed_.truth(); }
  // The plant side: what the camera/tracker and the F/T line deliver this millisecond.
  void sense(const sim::Measurements& m, const sim::Truth& tr);
  // The pipeline (what would run on the robot's real-time computer).
  control::Vec7 control(const sim::Measurements& m);
  void log_tick(const sim::Measurements& m, const sim::Truth& tr, const control::Vec7& tau);
  // Advances the testbed; false on a simulation error (recorded in the result).
  bool step(const control::Vec7& tau);
  // After the loop: the estimate of record, the logged forces, the result's counters.
  TrialResult finish(Clock::time_point wall0);

private:
  void interaction_forces();

  const Scenario& sc_;
  TrialSetup setup_;
  sim::Testbed bed_;
  model::MujocoRobotModel model_, scratch_;
  CatchingPipeline pipeline_;
  std::unique_ptr<DirectObjectSensor> direct_;
  std::unique_ptr<EventObjectSensor> events_;
  std::unique_ptr<StereoEventObjectSensor> stereo_;
  MeasurementChannel channel_;
  std::vector<ObjectMeasurement> fresh_;
  double dt_;
  std::size_t n_ticks_;
  TrialResult result_;
  std::vector<double> tick_us_, perception_us_;
  // The F/T reading as logged is tared while the robot is still, before the release (a lab
  // biases its sensor); the pipeline tares its own copy (pipeline.hpp).
  Eigen::Vector3d tare_sum_ = Eigen::Vector3d::Zero();
  int tare_n_ = 0;
  std::vector<Eigen::Vector3d> raw_force_;
  // Force-sensor transport delay (fault option).
  std::size_t ft_delay_ticks_;
  std::deque<Eigen::Vector3d> ft_line_;
  Eigen::Vector3d F_seen_ = Eigen::Vector3d::Zero();
  bool prediction_frozen_ = false;
};

TrialLoop::TrialLoop(const Scenario& sc)
    : sc_(sc),
      setup_(make_trial_setup(sc)),
      bed_(setup_.testbed),
      model_(bed_.model()),
      scratch_(bed_.model()),
      pipeline_(setup_.pipeline, model_, &scratch_),
      channel_(sc.perception.latency_s, sc.perception.dropout, sc.seed),
      dt_(bed_.config().control_dt_s),
      n_ticks_(static_cast<std::size_t>(std::llround(sc.duration_s / dt_))),
      ft_delay_ticks_(static_cast<std::size_t>(std::llround(sc.ft_sensor.delay_s / dt_))) {
  if (sc.perception.mode == "direct") {
    direct_ = std::make_unique<DirectObjectSensor>(setup_.direct);
  } else if (sc.perception.cameras == 2) {
    stereo_ = std::make_unique<StereoEventObjectSensor>(make_stereo_sensor_config(sc, bed_));
  } else {
    events_ = std::make_unique<EventObjectSensor>(make_event_sensor_config(sc, bed_));
  }
  fresh_.reserve(4096);
  result_.release_position_m = setup_.testbed.ball.position_m;
  result_.release_velocity_mps = setup_.testbed.ball.velocity_mps;
  metrics::TrialLog& log = result_.log;
  log.dt_s = dt_;
  log.ball_mass_kg = sc.ball.mass_kg;
  log.t_release_s = sc.ball.release_time_s;
  log.rows.reserve(n_ticks_);
  tick_us_.reserve(n_ticks_);
  perception_us_.reserve(n_ticks_);
  raw_force_.reserve(n_ticks_);
}

void TrialLoop::sense(const sim::Measurements& m, const sim::Truth& tr) {
  fresh_.clear();
  if (direct_) {
    ObjectMeasurement om;
    if (direct_->step(m.t_s, tr.ball_pos_m, om)) fresh_.push_back(om);
  } else {
    const auto tp = Clock::now();
    if (stereo_) stereo_->step(m.t_s, tr.ball_pos_m, fresh_);
    else events_->step(m.t_s, tr.ball_pos_m, fresh_);
    perception_us_.push_back(us_since(tp));
  }
  for (const auto& om : fresh_) channel_.push(om);
  ft_line_.push_back(m.force_world_N);
  F_seen_ = ft_line_.front();
  if (ft_line_.size() > ft_delay_ticks_) ft_line_.pop_front();
}

control::Vec7 TrialLoop::control(const sim::Measurements& m) {
  const auto t0 = Clock::now();
  channel_.deliver(m.t_s, pipeline_);
  RobotInput in;
  in.t_s = m.t_s;
  in.q = m.q;
  in.dq = m.dq;
  in.force_world_N = F_seen_;
  const control::Vec7 tau = pipeline_.tick(in);
  tick_us_.push_back(us_since(t0));
  return tau;
}

void TrialLoop::log_tick(const sim::Measurements& m, const sim::Truth& tr, const control::Vec7& tau) {
  const PipelineState& ps = pipeline_.state();
  if (m.t_s < sc_.ball.release_time_s || tare_n_ == 0) {
    tare_sum_ += m.force_world_N;
    ++tare_n_;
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
  row.normal = model_.catch_rotation().col(2);
  if (!sc_.method.empty() && sc_.method != "HOLD") {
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
  if (const control::HqpController* hqp = pipeline_.controller()) {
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
  row.safety_locked = bed_.safety().locked;
  raw_force_.push_back(m.force_world_N);
  result_.log.rows.push_back(row);
  // x~ and t_c: the estimate the robot acted on when POC started.
  if (!prediction_frozen_ && ps.phase == PipelinePhase::POC) {
    prediction_frozen_ = true;
    if (ps.has_prediction) {
      result_.log.t_c_est_s = ps.prediction.t_c;
      result_.log.x_c_est_m = ps.prediction.position;
      result_.catch_sigma_t_s = ps.prediction.sigma_t_c;
      result_.catch_sigma_m = ps.prediction.covariance.diagonal().head<3>().cwiseSqrt();
    }
  }
}

bool TrialLoop::step(const control::Vec7& tau) {
  if (bed_.step(tau) != sim::StepStatus::sim_error) return true;
  result_.sim_error = bed_.sim_error();
  return false;
}

// Logged force: the tared reading (F_raw_N) and the interaction force (F_N) with the basket's own
// inertia removed exactly as the pipeline's impact detector removes it (same payload mass, same
// finite-difference acceleration of the measured catching-point velocity).
void TrialLoop::interaction_forces() {
  const Eigen::Vector3d tare = tare_sum_ / std::max(tare_n_, 1);
  control::ImpactDetectorConfig dc = setup_.pipeline.impact;
  dc.force_threshold_N = 1e9;  // never fires: only the compensation is used
  control::ImpactDetector compensation(dc);
  compensation.tare(tare);
  for (std::size_t k = 0; k < result_.log.rows.size(); ++k) {
    metrics::LogRow& r = result_.log.rows[k];
    r.F_raw_N = raw_force_[k] - tare;
    compensation.update(r.t_s, raw_force_[k], r.v_mps);
    r.F_N = compensation.external_force();
  }
}

TrialResult TrialLoop::finish(Clock::time_point wall0) {
  const PipelineState& ps = pipeline_.state();
  metrics::TrialLog& log = result_.log;
  if (!prediction_frozen_ && ps.has_prediction) {
    log.t_c_est_s = ps.prediction.t_c;
    log.x_c_est_m = ps.prediction.position;
  }
  interaction_forces();
  log.safety_lock = bed_.safety().locked;
  log.lock_reason = bed_.safety().reason;
  log.t_lock_s = bed_.safety().t_lock_s;
  result_.safety_peaks = bed_.safety_peaks();
  result_.controller_tick = timing_of(tick_us_);
  result_.perception_tick = timing_of(perception_us_);
  result_.measurements = ps.measurements_total;
  result_.measurements_rejected = pipeline_.rejected_measurements();
  result_.measurements_lost = channel_.lost() + pipeline_.dropped_measurements();
  result_.plans = ps.plans;
  result_.poc_by_force = ps.poc_by_force;
  result_.t_poc_start_s = ps.t_poc_start_s;
  result_.catch_height_m = ps.catch_height_m;
  result_.events = events_ ? events_->events() : stereo_ ? stereo_->events() : 0;
  if (stereo_) {
    result_.stereo_fused = stereo_->counts().fused;
    result_.stereo_monocular = stereo_->counts().monocular;
    result_.stereo_rejected = stereo_->counts().rejected;
  }
  result_.simulated_s = static_cast<double>(log.rows.size()) * dt_;
  result_.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  return std::move(result_);
}

}  // namespace

TrialResult run_trial(const Scenario& sc) {
  const auto wall0 = Clock::now();
  TrialLoop loop(sc);
  for (std::size_t k = 0; k < loop.ticks(); ++k) {
    const sim::Measurements& m = loop.measure();
    const sim::Truth tr = loop.truth();
    loop.sense(m, tr);
    const control::Vec7 tau = loop.control(m);
    loop.log_tick(m, tr, tau);
    if (!loop.step(tau)) break;
  }
  return loop.finish(wall0);
}

}  // namespace imacatch::experiment
