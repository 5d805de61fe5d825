#include "imacatch/error.hpp"
#include "imacatch/catcher/pipeline.hpp"
#include "imacatch/catcher/level_out.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <stdexcept>
#include <string>

namespace imacatch::catcher {

namespace {

std::unique_ptr<control::StiffnessPolicy> make_policy(const PipelineConfig& c) {
  switch (c.method.poc) {
    case PocStiffness::low: return std::make_unique<control::ConstantStiffness>(control::ConstantStiffness::low());
    case PocStiffness::high: return std::make_unique<control::ConstantStiffness>(control::ConstantStiffness::high());
    case PocStiffness::switched:
      return std::make_unique<control::SwitchedStiffness>(control::SwitchedStiffness::high_to_low());
    case PocStiffness::variable:
      if (c.vic_profile == nullptr) {
        throw ConfigError("PipelineConfig.vic_profile",
                          "method " + c.method.name + " needs a learned stiffness profile (poc.stiffness_model)");
      }
      return std::make_unique<control::VariableStiffnessPolicy>(c.vic, *c.vic_profile);
    case PocStiffness::hold: break;
  }
  return std::make_unique<control::ConstantStiffness>(control::ConstantStiffness::high());
}

void check(bool ok, const std::string& field, double v) {
  require_in_range(ok, "PipelineConfig." + field, v);
}

}  // namespace

CatchingPipeline::CatchingPipeline(const PipelineConfig& cfg, control::RobotModel& model, control::RobotModel* dim_scratch)
    : cfg_(cfg),
      model_(&model),
      pre_(cfg),
      poc_(cfg.poc),
      impact_(cfg.impact),
      policy_(make_policy(cfg)),
      hold_(cfg.hqp.impedance) {
  check(cfg.dt_s > 0.0 && cfg.dt_s <= 0.01, "dt_s", cfg.dt_s);
  check(cfg.tare_duration_s >= 0.0, "tare_duration_s", cfg.tare_duration_s);
  check(std::isfinite(cfg.poc_after_tc_s), "poc_after_tc_s", cfg.poc_after_tc_s);
  const double ratio = cfg.planner.dt_p / cfg.dt_s;
  plan_period_ticks_ = static_cast<int>(std::lround(ratio));
  check(plan_period_ticks_ >= 1 && std::abs(ratio - plan_period_ticks_) < 1e-9, "planner.dt_p", cfg.planner.dt_p);
  if (!cfg_.method.is_hold()) {
    control::HqpControllerConfig hc = cfg.hqp;
    hc.dt_s = cfg.dt_s;
    hc.dim = cfg.method.has_redundancy_task();
    hc.dim_task.objective =
        cfg.method.redundancy == RedundancyTask::rmm ? control::ImpactObjective::rmm : control::ImpactObjective::dim;
    hqp_ = std::make_unique<control::HqpController>(hc, model, hc.dim ? dim_scratch : nullptr);
  }
  s_.catch_height_m = cfg.catching.catch_height_m;
}

void CatchingPipeline::add_measurement(const ObjectMeasurement& m) noexcept {
  if (queued_ >= kMaxMeasurementsPerTick) {
    ++dropped_;
    return;
  }
  queue_[static_cast<std::size_t>(queued_++)] = m;
}

int CatchingPipeline::rejected_measurements() const noexcept { return pre_.rejected_measurements(); }

const control::Vec7& CatchingPipeline::tick(const RobotInput& in) noexcept {
  s_.t_s = in.t_s;
  model_->update(in.q, in.dq);
  if (!started_) {
    started_ = true;
    q_hold_ = in.q;
    x_start_ = model_->catch_position();
    R_start_ = model_->catch_rotation();
    planning::ReferenceState s0;
    s0.t = in.t_s;
    s0.x.head<3>() = x_start_;
    pre_.reset(s0);
    if (hqp_) hqp_->reset(in.q, in.dq);
  }
  stage_perceive();
  stage_estimate();
  stage_plan();
  stage_detect_impact(in);
  stage_post_catch();
  stage_stiffness();
  stage_control(in);
  ++tick_index_;
  return s_.tau;
}

// perceive: the object measurements that arrived since the last tick feed the Kalman filter.
void CatchingPipeline::stage_perceive() noexcept {
  s_.measurements_this_tick = queued_;
  for (int i = 0; i < queued_; ++i) pre_.measure(queue_[static_cast<std::size_t>(i)]);
  s_.measurements_total += queued_;
  queued_ = 0;
}

// estimate: the filter's state in world coordinates; on planner ticks the catch prediction
// (sec:estimator), with the optional first-stage choice of the catching height.
void CatchingPipeline::stage_estimate() noexcept {
  pre_.estimate(s_.t_s, planner_tick(), s_);
}

// plan (PRC): every Delta t_p from the interpolator's reference state (sec:vm_planner); the 1 kHz
// reference is the interpolated plan. Not while holding.
void CatchingPipeline::stage_plan() noexcept { pre_.plan(s_.t_s, planner_tick() && !s_.holding, s_); }

bool CatchingPipeline::planner_tick() const noexcept {
  return s_.phase == PipelinePhase::PRC && !cfg_.method.is_hold() && tick_index_ % plan_period_ticks_ == 0;
}

// detect impact: the F/T sensor is tared while the robot is still; then ||F_ext|| > F_th starts
// POC (alg:stiff line 1). At the end of the estimated trajectory without an impact, VIC starts POC
// and the other methods hold (method.hpp, PreImpact).
void CatchingPipeline::stage_detect_impact(const RobotInput& in) noexcept {
  if (in.t_s < cfg_.tare_duration_s) {
    impact_.tare(in.force_world_N);
    s_.force_ext_N.setZero();
    return;
  }
  const bool fired = impact_.update(in.t_s, in.force_world_N, model_->catch_velocity().head<3>());
  s_.force_ext_N = impact_.external_force();
  if (fired) s_.impact_detected = true;
  if (s_.phase != PipelinePhase::PRC) return;
  if (fired) {
    start_poc(true);
    return;
  }
  // The estimated trajectory is over at t_c, or where the last loaded plan ends if earlier (a
  // later estimate of t_c inside the frozen window does not extend it: the reference would brake).
  const bool plan_over = pre_.plan_over(in.t_s - cfg_.poc_after_tc_s);
  const bool trajectory_over = !cfg_.method.is_hold() && s_.has_prediction &&
                               (in.t_s >= s_.prediction.t_c + cfg_.poc_after_tc_s || plan_over);
  if (!trajectory_over) return;
  if (cfg_.method.pre_impact() == PreImpact::start_poc) start_poc(false);
  else if (!s_.holding) start_hold();
}

// "the previous position and zero velocity (for safety reasons) references are provided, until
// the impact is detected" (sec:exp1D): the reference stops where it is; no more re-plans.
void CatchingPipeline::start_hold() noexcept {
  s_.holding = true;
  s_.t_hold_start_s = s_.t_s;
  pre_.hold(s_.t_s);
}

void CatchingPipeline::start_poc(bool by_force) noexcept {
  s_.phase = PipelinePhase::POC;
  s_.poc_by_force = by_force;
  s_.t_poc_start_s = s_.t_s;
  // The last pre-catch reference x_d^c, xdot_d^c (continuous switch).
  if (!cfg_.method.is_hold()) poc_.start(s_.t_s, pre_.reference().x.head<3>(), pre_.reference().v.head<3>());
  phi_poc_ = pre_.reference().x.tail<3>();
  level_T_s_ = level_out_duration(phi_poc_);
}

// The level-out cubic's duration (level_out.hpp): Delta t_poc, the planner's orientation limits
// (the same x_ang^max, xddot_ang^max the pre-catch plan obeys) and half of the controller's joint
// box at the configuration of the switch.
double CatchingPipeline::level_out_duration(const Eigen::Vector3d& phi) const noexcept {
  const planning::PlannerLimits& L = cfg_.planner.limits;
  LevelOutLimits lim;
  lim.t_min_s = poc_.duration();
  lim.w_max_radps = L.v_max.tail<3>().minCoeff();
  lim.a_max_radps2 = L.a_max.tail<3>().minCoeff();
  return catcher::level_out_duration(phi, model_->jacobian(), cfg_.hqp.limits, lim);
}

// The basket's orientation reference (orient_basket): the plan's orientation coordinates phi in
// PRC; in POC a cubic from the switch's phi back to 0 (horizontal, so that the ball comes to rest
// and does not roll off) over level_T_s_ (level_out_duration), with zero angular velocity at both
// ends.
// R_d = Exp(phi) R_start; the angular velocity reference is dphi/dt (exact while the rotation axis
// is fixed, as in the level-out; the CLIK's orientation error corrects the rest).
void CatchingPipeline::orientation_reference(control::CartesianReference& r) const noexcept {
  Eigen::Vector3d phi = pre_.reference().x.tail<3>(), dphi = pre_.reference().v.tail<3>();
  if (s_.phase == PipelinePhase::POC && poc_.started()) {
    const double T = level_T_s_;
    const double tau = std::clamp((s_.t_s - poc_.t0()) / T, 0.0, 1.0);
    phi = phi_poc_ * (1.0 - tau * tau * (3.0 - 2.0 * tau));
    dphi = phi_poc_ * (-6.0 * tau * (1.0 - tau) / T);
  }
  const double a = phi.norm();
  r.R_d = a > 1e-12 ? Eigen::Matrix3d(Eigen::AngleAxisd(a, phi / a) * R_start_) : R_start_;
  r.xdot_d.tail<3>() = dphi;
}

// post-catch: the cubic of sec:poc_online from the switch.
void CatchingPipeline::stage_post_catch() noexcept {
  control::CartesianReference& r = s_.reference;
  if (s_.phase == PipelinePhase::POC && poc_.started()) {
    const planning::PocSample ps = poc_.sample(s_.t_s);
    // eq:final_point puts x_f d_lim beyond the switch point; a switch a few um past the catch
    // height would put it outside the planner's workspace box: keep the reference inside it.
    const planning::PlannerLimits& box = cfg_.planner.limits;
    r.x_d = ps.x.cwiseMax(box.x_min.head<3>()).cwiseMin(box.x_max.head<3>());
    r.xdot_d.head<3>() = ps.v;
  } else {
    r.x_d = pre_.reference().x.head<3>();
    r.xdot_d.head<3>() = pre_.reference().v.head<3>();
  }
  r.xdot_d.tail<3>().setZero();
  r.R_d = R_start_;  // basket held horizontal (the planner's orientation axes aim at 0 too)
  if (cfg_.orient_basket) orientation_reference(r);
}

// stiffness: the method's policy (K_L, K_H, SIC, VIC = alg:stiff with eq:distance_scale).
void CatchingPipeline::stage_stiffness() noexcept {
  control::StiffnessInput& si = stiffness_in_;
  si.t_s = s_.t_s;
  const bool poc = s_.phase == PipelinePhase::POC;
  si.phase = poc ? control::CatchPhase::post_catch : control::CatchPhase::pre_catch;
  si.impact_detected = s_.impact_detected;
  si.time_since_impact_s = poc ? s_.t_s - s_.t_poc_start_s : 0.0;
  si.poc_progress = poc ? poc_.progress(model_->catch_position()) : 0.0;
  const control::StiffnessGains& g = policy_->gains(si);
  s_.reference.K_p = g.K_p;
  s_.reference.K_v = g.K_v;
}

// control: HQP (CLIK > DIM > regularisation) and the joint impedance; HOLD: joint impedance at
// the start configuration.
void CatchingPipeline::stage_control(const RobotInput& in) noexcept {
  control::CartesianReference& r = s_.reference;
  if (s_.has_prediction && s_.prediction.velocity.norm() > 1e-6) r.u = s_.prediction.velocity;
  // The redundancy level (-DIM/-RMM) prepares the arm "as if the impact is to occur at the
  // following time instant" (sec:mrm); once the impact is detected it is off and the level holds
  // |qdot|^2 alone (the arm keeps the configuration it reached). Left on in POC, -RMM pressed
  // joint 2 into its limit under K_H and the arm oscillated (VM-KH-RMM, README findings).
  r.dim_enabled = cfg_.method.has_redundancy_task() && !s_.impact_detected;
  if (!hqp_) {
    s_.tau = hold_.compute(*model_, in.q, in.dq, q_hold_, control::Vec7::Zero());
    s_.w_fd = std::nan("");
    s_.m_u = std::nan("");
    return;
  }
  s_.controller = hqp_->update_prepared(in.q, in.dq, r);  // the model was updated at (q, dq) by tick()
  s_.tau = hqp_->torque();
  s_.w_fd = hqp_->diagnostics().w_fd;
  s_.m_u = hqp_->diagnostics().m_u;
}

}  // namespace imacatch::catcher
