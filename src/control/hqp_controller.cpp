#include "imacatch/error.hpp"
#include "imacatch/control/hqp_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace imacatch::control {

std::string to_string(ControllerStatus s) {
  switch (s) {
    case ControllerStatus::ok: return "ok";
    case ControllerStatus::box_limited: return "box_limited";
    case ControllerStatus::torque_saturated: return "torque_saturated";
    case ControllerStatus::limits_recovery: return "limits_recovery";
    case ControllerStatus::dim_singular: return "dim_singular";
    case ControllerStatus::qp_partial: return "qp_partial";
    case ControllerStatus::qp_failed: return "qp_failed";
    case ControllerStatus::invalid_input: return "invalid_input";
  }
  return "unknown";
}

namespace {
const HqpControllerConfig& validated(const HqpControllerConfig& cfg, RobotModel& model, RobotModel* scratch) {
  if (!std::isfinite(cfg.dt_s) || cfg.dt_s <= 0.0 || cfg.dt_s > 0.1)
    throw ConfigError("HqpControllerConfig.dt_s", "must be in (0, 0.1] s");
  if (!std::isfinite(cfg.regularisation_weight) || cfg.regularisation_weight <= 0.0)
    throw ConfigError("HqpControllerConfig.regularisation_weight", "must be finite and > 0");
  if (cfg.dim && scratch == nullptr)
    throw ConfigError("HqpController", "dim = true needs a second RobotModel (dim_scratch)");
  if (scratch == &model)
    throw ConfigError("HqpController.dim_scratch", "must be a different RobotModel instance than model");
  if (!cfg.tau_max_Nm.allFinite() || (cfg.tau_max_Nm.array() <= 0.0).any())
    throw ConfigError("HqpControllerConfig.tau_max_Nm", "must be finite and > 0");
  const auto fraction_ok = [](double f) { return std::isfinite(f) && f > 0.0 && f <= 1.0; };
  if (!fraction_ok(cfg.spring_torque_fraction) || !fraction_ok(cfg.damping_torque_fraction))
    throw ConfigError("HqpControllerConfig.spring/damping_torque_fraction", "must be in (0, 1]");
  if (!std::isfinite(cfg.box_limited_residual) || cfg.box_limited_residual <= 0.0)
    throw ConfigError("HqpControllerConfig.box_limited_residual", "must be finite and > 0");
  return cfg;
}
}  // namespace

HqpController::HqpController(const HqpControllerConfig& cfg, RobotModel& model, RobotModel* dim_scratch)
    : cfg_(validated(cfg, model, dim_scratch)),
      model_(&model),
      scratch_(dim_scratch),
      clik_(cfg.velocity_feedforward, cfg.clik_linear_speed_max, cfg.clik_angular_speed_max),
      dim_(cfg.dim_task),
      limits_(cfg.limits),
      impedance_(cfg.impedance),
      stack_(7, 0, cfg.qp) {
  stack_.add_level("clik").task(Eigen::MatrixXd::Zero(6, 7), Eigen::VectorXd::Zero(6));  // eq:min_kyn_clik
  if (cfg_.dim) {
    dim_level_ = 1;
    stack_.add_level("dim").task(Eigen::MatrixXd::Zero(DynamicImpactMeasureTask::kRows, 7),
                                 Eigen::VectorXd::Zero(DynamicImpactMeasureTask::kRows));  // eq:min_mi_index
  }
  // With a damped DIM level the DIM level's optimum is unique, so a separate |qdot|^2 level would
  // only cost a solve; the damping rows then *are* the regularisation (and carry it alone on ticks
  // with DIM disabled). Pure paper row (gain 0): the regularisation level is kept.
  if (!cfg_.dim || cfg_.dim_task.gain == 0.0) stack_.add_level("regularisation").regularisation(cfg_.regularisation_weight);
  stack_.setup();
  tau_ = model_->gravity();
}

void HqpController::reset(const Vec7& q, const Vec7& dq) noexcept {
  q_prev_ = q;
  dq_prev_ = dq;
  q_star_ = q;
  dq_star_ = dq;
  clik_.reset();
  stack_.reset_warm_start();
  grad_valid_ = false;
  started_ = true;
}

ControllerStatus HqpController::update(const Vec7& q, const Vec7& dq, const CartesianReference& ref) noexcept {
  if (!accept_input(q, dq, ref)) return ControllerStatus::invalid_input;
  model_->update(q, dq);  // model
  return solve_tick(q, dq, ref);
}

ControllerStatus HqpController::update_prepared(const Vec7& q, const Vec7& dq, const CartesianReference& ref) noexcept {
  if (!accept_input(q, dq, ref)) return ControllerStatus::invalid_input;
  return solve_tick(q, dq, ref);
}

// Non-finite input: no solve, q* held, the velocity references zeroed.
bool HqpController::accept_input(const Vec7& q, const Vec7& dq, const CartesianReference& ref) noexcept {
  const bool ref_ok = ref.x_d.allFinite() && ref.R_d.allFinite() && ref.xdot_d.allFinite() &&
                      ref.K_p.allFinite() && ref.K_v.allFinite() && ref.u.allFinite();
  if (!q.allFinite() || !dq.allFinite() || !ref_ok) {
    if (started_) {
      dq_star_.setZero();
      dq_prev_.setZero();
    }
    return false;
  }
  if (!started_) reset(q, dq);
  return true;
}

ControllerStatus HqpController::solve_tick(const Vec7& q, const Vec7& dq, const CartesianReference& ref) noexcept {
  stage_clik(ref);                          // level 1
  const bool dim_ok = stage_dim(q, ref);    // level 2 (and w_fd, m_u for the log)
  const bool plain = stage_limits();        // shared box
  const int solved = stage_solve();         // HQP (2 all levels, 1 partial, 0 failed)
  stage_integrate(q, dq);                   // q* = q*_prev + qdot* dt, anti-windup
  stage_impedance(q, dq);                   // eq:joint_imp_ctrl
  stage_saturate();                         // |tau| <= tau_max, reported
  return status_of(solved, dim_ok, plain);
}

ControllerStatus HqpController::status_of(int solved, bool dim_ok, bool plain) const noexcept {
  if (solved == 0) return ControllerStatus::qp_failed;
  if (solved == 1) return ControllerStatus::qp_partial;
  if (diag_.torque_saturated) return ControllerStatus::torque_saturated;
  if (diag_.box_limited) return ControllerStatus::box_limited;
  if (!plain) return ControllerStatus::limits_recovery;
  if (!dim_ok) return ControllerStatus::dim_singular;
  return ControllerStatus::ok;
}

void HqpController::stage_clik(const CartesianReference& ref) noexcept {
  qp::HqpLevel& l = stack_.level(0);
  clik_.fill_level(*model_, ref, l.A(), l.b());
  diag_.pose_error = clik_.pose_error();
  diag_.clik_rhs = clik_.rhs();
}

bool HqpController::stage_dim(const Vec7& q, const CartesianReference& ref) noexcept {
  const DimValue v = evaluate_dim(*model_, ref.u, dim_.config().inverse);
  diag_.w_fd = v.w_fd;
  diag_.m_u = v.m_u;
  const double f = objective_value(v, dim_.config().objective);
  diag_.objective = f;
  diag_.dim_active = false;
  if (dim_level_ < 0) return true;
  qp::HqpLevel& l = stack_.level(dim_level_);
  if (!ref.dim_enabled) {
    regularisation_only(l);
    grad_valid_ = false;
    return true;
  }
  // RMM: the model's analytic gradient of 1/m_u, the whole of it every tick, when it has one.
  if (v.ok && dim_.config().objective == ImpactObjective::rmm && dim_.config().analytic_gradient &&
      model_->inverse_reflected_mass_gradient(ref.u, diag_.grad_w)) {
    dim_.fill_level(diag_.grad_w, f, cfg_.dt_s, l.A(), l.b());
    diag_.dim_active = true;
    return true;
  }
  // A round-robin gradient is only reused while u stays within ~5 deg of the u it was built for.
  const Eigen::Vector3d u_dir = ref.u.normalized();
  if (grad_valid_ && u_dir.dot(grad_u_) < 0.996) grad_valid_ = false;
  const int k = grad_valid_ ? dim_.config().components_per_tick : 7;
  if (!v.ok || !dim_.gradient_components(*scratch_, q, ref.u, f, grad_cursor_, k, diag_.grad_w)) {
    regularisation_only(l);
    grad_valid_ = false;
    return false;
  }
  grad_cursor_ = (grad_cursor_ + k) % 7;
  if (!grad_valid_) grad_u_ = u_dir;
  grad_valid_ = true;
  dim_.fill_level(diag_.grad_w, f, cfg_.dt_s, l.A(), l.b());
  diag_.dim_active = true;
  return true;
}

// DIM level without its row: |w qdot|^2 (the regularisation), or nothing if a regularisation
// level follows.
void HqpController::regularisation_only(qp::HqpLevel& l) noexcept {
  DynamicImpactMeasureTask::clear_level(l.A(), l.b());
  if (stack_.levels() == 2)
    for (int i = 0; i < 7; ++i) l.A()(1 + i, i) = cfg_.regularisation_weight;
}

bool HqpController::stage_limits() noexcept {
  const bool plain = limits_.compute(q_prev_, dq_prev_, cfg_.dt_s, lb_, ub_);
  stack_.lb() = lb_;
  stack_.ub() = ub_;
  diag_.lb = lb_;
  diag_.ub = ub_;
  return plain;
}

int HqpController::stage_solve() noexcept {
  const qp::Status s = stack_.solve();
  const qp::HqpInfo& info = stack_.info();
  diag_.qp_status = s;
  diag_.qp_iterations = info.iterations;
  diag_.qp_failed_level = info.failed_level;
  diag_.qp_time_s = info.solve_time_s;
  if (s == qp::Status::optimal && stack_.x().allFinite()) {
    dq_star_ = stack_.x();
    diag_.clik_residual = stack_.level(0).residual().norm();
    return 2;
  }
  if (info.failed_level > 0 && stack_.x().allFinite()) {
    // x() is the optimum of the levels above the failed one (box and CLIK respected).
    dq_star_ = stack_.x();
    diag_.clik_residual = stack_.level(0).residual().norm();
    stack_.reset_warm_start();
    return 1;
  }
  // Fallback: stop as fast as the box allows.
  for (int i = 0; i < 7; ++i) dq_star_(i) = std::clamp(0.0, lb_(i), ub_(i));
  diag_.clik_residual = (model_->jacobian() * dq_star_ - clik_.rhs()).norm();
  stack_.reset_warm_start();
  return 0;
}

namespace {
// The band of the header: x is kept within `bound` of the measured value (clamped to its edge).
double clamp_to_band(double x, double measured, double bound) noexcept {
  return std::clamp(x, measured - bound, measured + bound);
}
// Conditional integration (near the position box): x_new is kept only if it stays within `bound`
// of the measured value, or does not move further away from it than x_old was; else x_old.
double integrate_conditionally(double x_old, double x_new, double measured, double bound) noexcept {
  const double e_new = std::abs(x_new - measured);
  if (e_new <= bound || e_new <= std::abs(x_old - measured)) return x_new;
  return x_old;
}
}  // namespace

// Joint i's previous reference q*_prev is within the distance the controller's box needs to stop
// the joint from its velocity limit, dq_lim^2 / (2 ddq_lim), of its nearer position limit, and the
// arm moves away from that limit (measured velocity dq_i).
bool HqpController::rebounding_from_position_box(int i, double dq_i) const noexcept {
  const double v = limits_.dq_lim()(i), a = limits_.ddq_lim()(i);
  const double d_hi = limits_.q_hi()(i) - q_prev_(i), d_lo = q_prev_(i) - limits_.q_lo()(i);
  const bool upper = d_hi < d_lo;
  if (std::min(d_hi, d_lo) >= v * v / (2.0 * a)) return false;
  return upper ? dq_i < 0.0 : dq_i > 0.0;
}

void HqpController::stage_integrate(const Vec7& q, const Vec7& dq) noexcept {
  q_star_ = q_prev_ + dq_star_ * cfg_.dt_s;
  diag_.box_limited = diag_.clik_residual > cfg_.box_limited_residual;
  diag_.speed_capped = clik_.speed_capped();
  diag_.windup_limited = false;
  if (cfg_.anti_windup) {
    // Bounds of the header: the spring and the damper each within their share of tau_max.
    const Vec7& kq = impedance_.config().stiffness_Nm_per_rad;
    const Vec7& kd = impedance_.damping();
    for (int i = 0; i < 7; ++i) {
      const double e_max = kq(i) > 0.0 ? cfg_.spring_torque_fraction * cfg_.tau_max_Nm(i) / kq(i) : INFINITY;
      const double v_max = kd(i) > 0.0 ? cfg_.damping_torque_fraction * cfg_.tau_max_Nm(i) / kd(i) : INFINITY;
      double qs = 0.0, vs = 0.0;
      if (rebounding_from_position_box(i, dq(i))) {
        qs = integrate_conditionally(q_prev_(i), q_star_(i), q(i), e_max);
        vs = integrate_conditionally(dq_prev_(i), dq_star_(i), dq(i), v_max);
      } else {
        qs = clamp_to_band(q_star_(i), q(i), e_max);
        // Never to a velocity outside the position and velocity rows at q* (the acceleration
        // row about it would start from outside the box).
        double v_lo = 0.0, v_hi = 0.0;
        limits_.position_velocity_rows(i, qs, cfg_.dt_s, v_lo, v_hi);
        vs = std::clamp(clamp_to_band(dq_star_(i), dq(i), v_max), std::min(v_lo, dq_star_(i)), std::max(v_hi, dq_star_(i)));
      }
      if (qs != q_star_(i) || vs != dq_star_(i)) diag_.windup_limited = true;
      q_star_(i) = qs;
      dq_prev_(i) = vs;
    }
  } else {
    dq_prev_ = dq_star_;
  }
  q_prev_ = q_star_;
}

void HqpController::stage_impedance(const Vec7& q, const Vec7& dq) noexcept {
  tau_ = impedance_.compute(*model_, q, dq, q_star_, dq_star_);
}

void HqpController::stage_saturate() noexcept {
  diag_.tau_unclamped = tau_;
  diag_.torque_saturated = false;
  for (int i = 0; i < 7; ++i) {
    const double lim = cfg_.tau_max_Nm(i);
    if (std::abs(tau_(i)) > lim) {
      diag_.torque_saturated = true;
      tau_(i) = std::clamp(tau_(i), -lim, lim);
    }
  }
}

}  // namespace imacatch::control
