#include "imacatch/error.hpp"
#include "imacatch/sim/testbed.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace imacatch::sim {

namespace {

constexpr int kArm = 7;
constexpr double kPi = 3.14159265358979323846;

// MuJoCo's default error handler waits on stdin and exits: replace it (DESIGN.md). Errors throw
// (caught by Testbed::step and turned into StepStatus::sim_error); warnings are only counted by
// MuJoCo in d->warning[] which the testbed checks after every physics step.
void on_mujoco_error(const char* msg) { throw std::runtime_error(std::string("MuJoCo error: ") + msg); }
thread_local char g_last_warning[256] = {0};
void on_mujoco_warning(const char* msg) {
  std::snprintf(g_last_warning, sizeof(g_last_warning), "%s", msg);
}

void install_handlers() {
  mju_user_error = on_mujoco_error;
  mju_user_warning = on_mujoco_warning;
}

[[noreturn]] void bad_config(const std::string& field, const std::string& why) {
  throw ConfigError("TestbedConfig." + field, why);
}

bool finite3(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

double unilateral_restitution(double zeta) {
  // Non-dimensional (omega = 1, impact speed 1) linear spring-damper contact that cannot pull:
  // penetration x'' = -2 zeta x' - x from x = 0, x' = 1; the contact opens when its force
  // 2 zeta x' + x reaches zero. Returns the rebound speed ratio. RK4, step 1e-4.
  double x = 0.0, v = 1.0;
  const double h = 1e-4;
  const auto acc = [zeta](double xx, double vv) { return -2.0 * zeta * vv - xx; };
  for (int k = 0; k < 200000; ++k) {
    const double f0 = 2.0 * zeta * v + x;
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    const double xn = x + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double vn = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    const double f1 = 2.0 * zeta * vn + xn;
    if (k > 0 && f1 <= 0.0) {
      const double s = f0 / (f0 - f1);  // linear interpolation to the zero of the force
      return -(v + s * (vn - v));
    }
    x = xn;
    v = vn;
  }
  return 0.0;
}

std::array<double, 2> restitution_solref(double restitution, double stiffness) {
  if (!(restitution > 0.0 && restitution < 1.0))
    throw ConfigError("restitution", "must be in (0, 1), got " + std::to_string(restitution));
  if (!(stiffness > 0.0) || !std::isfinite(stiffness))
    throw ConfigError("contact stiffness", "must be > 0, got " + std::to_string(stiffness));
  // Start from the two-sided oscillator (zeta = -ln e / sqrt(pi^2 + ln^2 e), DESIGN.md), then
  // correct for the contact opening when its force reaches zero (a MuJoCo contact cannot pull),
  // which makes the rebound faster than exp(-zeta pi / sqrt(1 - zeta^2)) (e = 0.3 would come out
  // as 0.40): bisection on zeta for the unilateral model's restitution.
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (unilateral_restitution(mid) > restitution) lo = mid; else hi = mid;
  }
  const double zeta = 0.5 * (lo + hi);
  return {-stiffness, -2.0 * zeta * std::sqrt(stiffness)};
}

namespace {

// The stages of construction: the configuration checked (names the field), the MJCF loaded and
// its named parts found, the physics step and the ball/contact/basket written into the model.
void validate_config(const TestbedConfig& cfg) {
  if (!(cfg.control_dt_s > 0.0) || !std::isfinite(cfg.control_dt_s))
    bad_config("control_dt_s", "must be > 0");
  const BallConfig& b = cfg.ball;
  if (!(b.mass_kg > 0.0) || !std::isfinite(b.mass_kg)) bad_config("ball.mass_kg", "must be > 0");
  if (!(b.radius_m > 0.0) || !std::isfinite(b.radius_m)) bad_config("ball.radius_m", "must be > 0");
  if (!(b.restitution > 0.0 && b.restitution < 1.0)) bad_config("ball.restitution", "must be in (0, 1)");
  if (!(b.contact_stiffness > 0.0) || !std::isfinite(b.contact_stiffness))
    bad_config("ball.contact_stiffness", "must be > 0");
  if (!(b.friction >= 0.0) || !std::isfinite(b.friction)) bad_config("ball.friction", "must be >= 0");
  if (!finite3(b.position_m)) bad_config("ball.position_m", "must be finite");
  if (!finite3(b.velocity_mps)) bad_config("ball.velocity_mps", "must be finite");
  if (!(b.release_time_s >= 0.0) || !std::isfinite(b.release_time_s))
    bad_config("ball.release_time_s", "must be >= 0");
  if (!(cfg.ft.noise_force_N >= 0.0) || !std::isfinite(cfg.ft.noise_force_N)) bad_config("ft.noise_force_N", "must be >= 0");
  if (!(cfg.ft.noise_torque_Nm >= 0.0) || !std::isfinite(cfg.ft.noise_torque_Nm)) bad_config("ft.noise_torque_Nm", "must be >= 0");
  if (!(cfg.ft.bandwidth_hz >= 0.0) || !std::isfinite(cfg.ft.bandwidth_hz)) bad_config("ft.bandwidth_hz", "must be >= 0");
  try {
    cfg.ft.anti_alias.validate("ft.anti_alias");
  } catch (const ConfigError& e) {
    throw ConfigError("TestbedConfig." + e.site().field, e.why());
  }
  const BasketConfig& bk = cfg.basket;
  if (!(bk.half_size_m > b.radius_m) || !std::isfinite(bk.half_size_m))
    bad_config("basket.half_size_m", "must be finite and larger than the ball radius");
  if (!(bk.rim_height_m >= 0.0) || !std::isfinite(bk.rim_height_m)) bad_config("basket.rim_height_m", "must be >= 0");
  if (!(bk.rolling_resistance_m >= 0.0) || !std::isfinite(bk.rolling_resistance_m))
    bad_config("basket.rolling_resistance_m", "must be >= 0");
  const SafetyConfig& s = cfg.safety;
  const auto positive7 = [](const Vec7& v) { return v.allFinite() && (v.array() > 0.0).all(); };
  if (!positive7(s.tau_max_Nm)) bad_config("safety.tau_max_Nm", "must be > 0");
  if (!positive7(s.tau_rate_max_Nm_per_s)) bad_config("safety.tau_rate_max_Nm_per_s", "must be > 0");
  if (!positive7(s.collision_torque_Nm)) bad_config("safety.collision_torque_Nm", "must be > 0");
  if (!positive7(s.dq_max_radps)) bad_config("safety.dq_max_radps", "must be > 0");
  if (!(s.collision_wrench.allFinite() && (s.collision_wrench.array() > 0.0).all()))
    bad_config("safety.collision_wrench", "must be > 0");
  if (!positive7(s.collision_torque_nominal_Nm)) bad_config("safety.collision_torque_nominal_Nm", "must be > 0");
  if (!(s.collision_wrench_nominal.allFinite() && (s.collision_wrench_nominal.array() > 0.0).all()))
    bad_config("safety.collision_wrench_nominal", "must be > 0");
  if (!(s.motion_accel_threshold_radps2 >= 0.0) || !std::isfinite(s.motion_accel_threshold_radps2))
    bad_config("safety.motion_accel_threshold_radps2", "must be >= 0");
  if (!(s.torque_sensor_range_Nm >= 0.0) || !std::isfinite(s.torque_sensor_range_Nm))
    bad_config("safety.torque_sensor_range_Nm", "must be >= 0");
  if (!(s.command_cutoff_hz >= 0.0) || !std::isfinite(s.command_cutoff_hz)) bad_config("safety.command_cutoff_hz", "must be >= 0");
  if (!(s.observer_gain_per_s > 0.0) || s.observer_gain_per_s * cfg.control_dt_s >= 1.0)
    bad_config("safety.observer_gain_per_s", "must be > 0 and < 1/control_dt_s");
  if (!(s.ee_lin_vel_max_mps > 0.0) || !(s.ee_ang_vel_max_radps > 0.0))
    bad_config("safety.ee_*_vel_max", "must be > 0");
  if (!cfg.q0.allFinite()) bad_config("q0", "must be finite");

}

}  // namespace

Testbed::Testbed(const TestbedConfig& cfg) : cfg_(cfg) {
  install_handlers();
  validate_config(cfg);
  // --- load the model ---
  if (!std::filesystem::exists(cfg.model_file))
    throw std::runtime_error("Testbed: model file '" + cfg.model_file + "' does not exist");
  char err[1024] = {0};
  m_ = mj_loadXML(cfg.model_file.c_str(), nullptr, err, sizeof(err));
  if (m_ == nullptr)
    throw std::runtime_error("Testbed: cannot load MJCF '" + cfg.model_file + "': " + err);

  try {
    find_model_parts();
    configure_physics();
    configure_ball_contacts();
    shape_basket();

    d_ = mj_makeData(m_);
    if (d_ == nullptr) throw std::runtime_error("Testbed: mj_makeData failed");
    mj_setConst(m_, d_);
    robot_ = std::make_unique<model::MujocoRobotModel>(m_, "catch_point");
  } catch (...) {
    if (d_ != nullptr) mj_deleteData(d_);
    mj_deleteModel(m_);
    d_ = nullptr;
    m_ = nullptr;
    throw;
  }
  anti_alias_ = LowPass6(cfg.ft.anti_alias, m_->opt.timestep);
  rng_.seed(cfg.ft.seed);
  safety_.reason.reserve(256);
  reset();
}

void Testbed::find_model_parts() {
  const TestbedConfig& cfg = cfg_;
  const auto need = [&](int id, const char* kind, const char* name) {
    if (id < 0)
      throw std::runtime_error("Testbed: model '" + cfg.model_file + "' has no " + kind + " named '" + name + "'");
    return id;
  };
  ball_body_ = need(mj_name2id(m_, mjOBJ_BODY, "ball"), "body", "ball");
  ball_geom_ = need(mj_name2id(m_, mjOBJ_GEOM, "ball"), "geom", "ball");
  const int bj = need(mj_name2id(m_, mjOBJ_JOINT, "ball_free"), "joint", "ball_free");
  if (m_->jnt_type[bj] != mjJNT_FREE) throw std::runtime_error("Testbed: joint 'ball_free' must be a free joint");
  ball_qpos_ = m_->jnt_qposadr[bj];
  ball_dof_ = m_->jnt_dofadr[bj];
  basket_body_ = need(mj_name2id(m_, mjOBJ_BODY, "basket"), "body", "basket");
  ft_site_ = need(mj_name2id(m_, mjOBJ_SITE, "ft_site"), "site", "ft_site");
  catch_site_ = need(mj_name2id(m_, mjOBJ_SITE, "catch_point"), "site", "catch_point");
  const int fs = need(mj_name2id(m_, mjOBJ_SENSOR, "ft_force"), "sensor", "ft_force");
  const int ts = need(mj_name2id(m_, mjOBJ_SENSOR, "ft_torque"), "sensor", "ft_torque");
  force_adr_ = m_->sensor_adr[fs];
  torque_adr_ = m_->sensor_adr[ts];
  if (m_->nu != kArm) throw std::runtime_error("Testbed: model must have 7 actuators, has " + std::to_string(m_->nu));
  for (int i = 0; i < kArm; ++i) {
    const std::string jn = "joint" + std::to_string(i + 1);
    const int j = need(mj_name2id(m_, mjOBJ_JOINT, jn.c_str()), "joint", jn.c_str());
    arm_body_[static_cast<std::size_t>(i)] = m_->jnt_bodyid[j];
    if (m_->actuator_trnid[2 * i] != j)
      throw std::runtime_error("Testbed: actuator " + std::to_string(i) + " must drive " + jn);
    const double lo = m_->jnt_range[2 * j], hi = m_->jnt_range[2 * j + 1];
    if (cfg.q0(i) <= lo || cfg.q0(i) >= hi)
      bad_config("q0", "joint " + std::to_string(i + 1) + " value " + std::to_string(cfg.q0(i)) +
                           " outside its range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
}

void Testbed::configure_physics() {
  const TestbedConfig& cfg = cfg_;
  const BallConfig& b = cfg.ball;
  if (cfg.physics_dt_s < 0.0 || !std::isfinite(cfg.physics_dt_s)) bad_config("physics_dt_s", "must be >= 0");
  if (cfg.physics_dt_s > 0.0) m_->opt.timestep = cfg.physics_dt_s;
  const double ts_phys = m_->opt.timestep;
  substeps_ = static_cast<int>(std::lround(cfg.control_dt_s / ts_phys));
  if (substeps_ < 1 || std::abs(substeps_ * ts_phys - cfg.control_dt_s) > 1e-9)
    bad_config("control_dt_s", std::to_string(cfg.control_dt_s) + " s is not a multiple of the model's physics step " +
                                   std::to_string(ts_phys) + " s");
  if (std::sqrt(b.contact_stiffness) * ts_phys > 1.0)
    bad_config("ball.contact_stiffness", "sqrt(k) * physics step = " + std::to_string(std::sqrt(b.contact_stiffness) * ts_phys) +
                                             " > 1: the contact is not resolved (use a smaller k or timestep)");
}

void Testbed::configure_ball_contacts() {
  const BallConfig& b = cfg_.ball;
  // --- ball: mass, size, solid-sphere inertia ---
  m_->body_mass[ball_body_] = b.mass_kg;
  for (int k = 0; k < 3; ++k) m_->body_inertia[3 * ball_body_ + k] = 0.4 * b.mass_kg * b.radius_m * b.radius_m;
  m_->geom_size[3 * ball_geom_] = b.radius_m;
  m_->geom_rbound[ball_geom_] = b.radius_m;
  // --- every contact the ball can make uses the configured restitution/stiffness: the ball is
  // the only geom that collides with others (contype/conaffinity), so giving all geoms the same
  // solref/solimp makes the mixed pair value exactly the configured one. solimp 0.99 makes the
  // contact follow the reference spring-damper almost exactly (d = 0.99).
  const auto sr = restitution_solref(b.restitution, b.contact_stiffness);
  for (int g = 0; g < m_->ngeom; ++g) {
    m_->geom_solref[mjNREF * g + 0] = sr[0];
    m_->geom_solref[mjNREF * g + 1] = sr[1];
    const double si[5] = {0.99, 0.99, 0.001, 0.5, 2.0};
    for (int k = 0; k < mjNIMP && k < 5; ++k) m_->geom_solimp[mjNIMP * g + k] = si[k];
    m_->geom_solmix[g] = 1.0;
    if (g == ball_geom_ || m_->geom_bodyid[g] == basket_body_) m_->geom_friction[3 * g] = b.friction;
  }
}

Testbed::~Testbed() {
  robot_.reset();
  if (d_ != nullptr) mj_deleteData(d_);
  if (m_ != nullptr) mj_deleteModel(m_);
}

std::string Testbed::sim_error() const { return std::string(sim_error_.data()); }

void Testbed::shape_basket() {
  // The model's plate (basket_plate, a box) and its four rim boxes (basket_rim_{px,nx,py,ny}),
  // resized to BasketConfig around the plate's centre; the rim keeps its thickness and stands on
  // the plate's top face. Masses and inertias are the model's (compiled) ones.
  const auto geom = [this](const char* name) {
    const int g = mj_name2id(m_, mjOBJ_GEOM, name);
    if (g < 0 || m_->geom_type[g] != mjGEOM_BOX)
      throw std::runtime_error(std::string("Testbed: model '") + cfg_.model_file + "' has no box geom named '" + name + "'");
    return g;
  };
  const int plate = geom("basket_plate");
  const int rims[4] = {geom("basket_rim_px"), geom("basket_rim_nx"), geom("basket_rim_py"), geom("basket_rim_ny")};
  const double h = cfg_.basket.half_size_m, rim = std::max(cfg_.basket.rim_height_m, 1e-4);
  mjtNum* ps = m_->geom_size + 3 * plate;
  const double top = m_->geom_pos[3 * plate + 2] + ps[2];
  const double t = m_->geom_size[3 * rims[0]];  // rim half thickness
  ps[0] = ps[1] = h;
  m_->geom_rbound[plate] = std::sqrt(ps[0] * ps[0] + ps[1] * ps[1] + ps[2] * ps[2]);
  for (int k = 0; k < 4; ++k) {
    const int g = rims[k];
    const bool along_x = k < 2;  // px/nx rims sit at +-x and run along y
    const double sign = (k % 2 == 0) ? 1.0 : -1.0;
    mjtNum* sz = m_->geom_size + 3 * g;
    mjtNum* pos = m_->geom_pos + 3 * g;
    sz[0] = along_x ? t : h - 2.0 * t;
    sz[1] = along_x ? h : t;
    sz[2] = 0.5 * rim;
    pos[0] = along_x ? sign * (h - t) : m_->geom_pos[3 * plate];
    pos[1] = along_x ? m_->geom_pos[3 * plate + 1] : sign * (h - t);
    pos[2] = top + 0.5 * rim;
    m_->geom_rbound[g] = std::sqrt(sz[0] * sz[0] + sz[1] * sz[1] + sz[2] * sz[2]);
    if (cfg_.basket.rim_height_m <= 0.0) m_->geom_contype[g] = m_->geom_conaffinity[g] = 0;  // no rim
  }
  if (cfg_.basket.rolling_resistance_m > 0.0) {
    m_->geom_condim[ball_geom_] = 6;
    for (int g = 0; g < m_->ngeom; ++g)
      if (g == ball_geom_ || m_->geom_bodyid[g] == basket_body_) m_->geom_friction[3 * g + 2] = cfg_.basket.rolling_resistance_m;
  }
}

void Testbed::hold_ball() noexcept {
  const Eigen::Vector3d& p = cfg_.ball.position_m;
  for (int k = 0; k < 3; ++k) d_->qpos[ball_qpos_ + k] = p(k);
  d_->qpos[ball_qpos_ + 3] = 1.0;
  for (int k = 4; k < 7; ++k) d_->qpos[ball_qpos_ + k] = 0.0;
  for (int k = 0; k < 6; ++k) d_->qvel[ball_dof_ + k] = 0.0;
}

void Testbed::apply_brakes() noexcept {
  for (int i = 0; i < kArm; ++i) {
    d_->qpos[i] = q_lock_(i);
    d_->qvel[i] = 0.0;
  }
}

void Testbed::reset() {
  install_handlers();
  mj_resetData(m_, d_);
  for (int i = 0; i < kArm; ++i) d_->qpos[i] = cfg_.q0(i);
  hold_ball();
  released_ = false;
  if (cfg_.ball.release_time_s <= 0.0) {
    released_ = true;
    for (int k = 0; k < 3; ++k) d_->qvel[ball_dof_ + k] = cfg_.ball.velocity_mps(k);
  }
  safety_.locked = false;
  safety_.reason.clear();
  safety_.t_lock_s = -1.0;
  peaks_ = SafetyPeaks{};
  sim_error_.fill(0);
  g_last_warning[0] = 0;
  peak_raw_force_ = 0.0;
  rng_.seed(cfg_.ft.seed);
  normal_.reset();
  ft_first_ = true;
  obs_first_ = true;
  dq_prev_.setZero();
  u_prev_.setZero();

  // Before t = 0 the robot holds itself (gravity compensation, as the real robot does): the
  // first state is at rest with the motors applying g(q0).
  robot_->update(cfg_.q0, Vec7::Zero());
  tau_applied_ = robot_->gravity();
  for (int i = 0; i < kArm; ++i) d_->ctrl[i] = tau_applied_(i);
  mj_forward(m_, d_);
  read_sensors();
}

void Testbed::engage_brakes(const char* reason) noexcept {
  if (safety_.locked) return;
  lock("brakes", -1, 0.0, 0.0, reason);
}

void Testbed::lock(const char* kind, int joint, double value, double limit, const char* what) noexcept {
  if (safety_.locked) return;
  char buf[256];
  if (joint >= 0)
    std::snprintf(buf, sizeof(buf), "%s: joint %d %s %.4g > %.4g", kind, joint + 1, what, value, limit);
  else if (limit > 0.0)
    std::snprintf(buf, sizeof(buf), "%s: %s %.4g > %.4g", kind, what, value, limit);
  else
    std::snprintf(buf, sizeof(buf), "%s: %s", kind, what);
  safety_.locked = true;
  safety_.reason.assign(buf);  // capacity reserved in the constructor: no allocation
  safety_.t_lock_s = d_->time;
  q_lock_ = meas_.q;
}

void Testbed::physics_substep() noexcept {
  if (!released_ && d_->time + 0.5 * m_->opt.timestep >= cfg_.ball.release_time_s) {
    released_ = true;
    hold_ball();
    for (int k = 0; k < 3; ++k) d_->qvel[ball_dof_ + k] = cfg_.ball.velocity_mps(k);
  }
  if (!released_) hold_ball();
  if (safety_.locked) apply_brakes();
  if (cfg_.gaz_friction) {
    // Gaz et al. 2019: tau_f = phi1 / (1 + exp(-phi2 (dq + phi3))) - phi1 / (1 + exp(-phi2 phi3)),
    // the torque the motor spends on friction; it acts against the joint as a generalized force.
    static constexpr double phi1[7] = {0.54615, 0.87224, 0.64068, 1.2794, 0.83904, 0.30301, 0.56489};
    static constexpr double phi2[7] = {5.1181, 9.0657, 10.136, 5.5903, 8.3469, 17.133, 10.336};
    static constexpr double phi3[7] = {0.039533, 0.025882, -0.04607, 0.036194, 0.026226, -0.021047, 0.0035526};
    for (int i = 0; i < kArm; ++i) {
      const double v = d_->qvel[i];
      d_->qfrc_applied[i] = -(phi1[i] / (1.0 + std::exp(-phi2[i] * (v + phi3[i]))) -
                              phi1[i] / (1.0 + std::exp(-phi2[i] * phi3[i])));
    }
  }
  mj_step1(m_, d_);
  mj_step2(m_, d_);
  if (!released_) hold_ball();
  if (safety_.locked) apply_brakes();
  LowPass6::Vec6 raw;
  for (int k = 0; k < 3; ++k) {
    raw(k) = d_->sensordata[force_adr_ + k];
    raw(3 + k) = d_->sensordata[torque_adr_ + k];
  }
  anti_alias_.update(raw);
  const double f = std::sqrt(d_->sensordata[force_adr_] * d_->sensordata[force_adr_] +
                             d_->sensordata[force_adr_ + 1] * d_->sensordata[force_adr_ + 1] +
                             d_->sensordata[force_adr_ + 2] * d_->sensordata[force_adr_ + 2]);
  peak_raw_force_ = std::max(peak_raw_force_, f);
}

void Testbed::read_sensors() noexcept {
  meas_.t_s = d_->time;
  for (int i = 0; i < kArm; ++i) {
    meas_.q(i) = d_->qpos[i];
    meas_.dq(i) = d_->qvel[i];
  }
  // Link-side joint torque: the torque the parent link transmits to link i about the joint axis,
  // cdof_i . cfrc_int[body_i] (both com-based spatial vectors; cfrc_int from mj_rnePostConstraint,
  // which mj_step runs for the force/torque sensors). Armature (rotor inertia) and damping (motor
  // friction) sit on the motor side and are not in it. Like the F/T values, it belongs to the
  // start of the last physics substep (t - 0.25 ms): a sensor latency of one substep.
  for (int i = 0; i < kArm; ++i) {
    const mjtNum* cdof = d_->cdof + 6 * i;
    const mjtNum* cf = d_->cfrc_int + 6 * arm_body_[static_cast<std::size_t>(i)];
    double t = 0.0;
    for (int k = 0; k < 6; ++k) t += cdof[k] * cf[k];
    const double range = cfg_.safety.torque_sensor_range_Nm;
    meas_.tau_J(i) = range > 0.0 ? std::clamp(t, -range, range) : t;
  }

  // F/T sensor: anti-alias-filtered reading (site frame, filtered at the physics rate), + noise,
  // + the optional extra first-order low-pass at the control rate.
  if (ft_first_) {
    LowPass6::Vec6 raw;
    for (int k = 0; k < 3; ++k) {
      raw(k) = d_->sensordata[force_adr_ + k];
      raw(3 + k) = d_->sensordata[torque_adr_ + k];
    }
    anti_alias_.reset(raw);
  }
  Eigen::Vector3d f = anti_alias_.output().head<3>();
  Eigen::Vector3d t = anti_alias_.output().tail<3>();
  if (cfg_.ft.noise_force_N > 0.0)
    for (int k = 0; k < 3; ++k) f(k) += cfg_.ft.noise_force_N * normal_(rng_);
  if (cfg_.ft.noise_torque_Nm > 0.0)
    for (int k = 0; k < 3; ++k) t(k) += cfg_.ft.noise_torque_Nm * normal_(rng_);
  if (cfg_.ft.bandwidth_hz > 0.0 && !ft_first_) {
    const double a = 1.0 - std::exp(-2.0 * kPi * cfg_.ft.bandwidth_hz * cfg_.control_dt_s);
    ft_f_filt_ += a * (f - ft_f_filt_);
    ft_t_filt_ += a * (t - ft_t_filt_);
  } else {
    ft_f_filt_ = f;
    ft_t_filt_ = t;
  }
  ft_first_ = false;
  meas_.force_sensor_N = ft_f_filt_;
  meas_.torque_sensor_Nm = ft_t_filt_;
  Eigen::Matrix3d r;
  for (int a = 0; a < 3; ++a)
    for (int c = 0; c < 3; ++c) r(a, c) = d_->site_xmat[9 * ft_site_ + 3 * a + c];
  meas_.force_world_N.noalias() = r * ft_f_filt_;
  meas_.torque_world_Nm.noalias() = r * ft_t_filt_;

  // The robot's model at the measured state; momentum observer for tau_ext_hat
  // (p = M_L dq, dp/dt = tau_J + tau_ext + C^T dq - g, C^T dq - g = dM/dt dq - (C dq + g)).
  robot_->update(meas_.q, meas_.dq);
  control::Mat7 m_link = robot_->mass();
  m_link.diagonal() -= robot_->armature();
  const Vec7 p = m_link * meas_.dq;
  const double dt = cfg_.control_dt_s;
  if (obs_first_) {
    obs_p0_ = p;
    obs_integral_.setZero();
    m_link_prev_ = m_link;
    obs_first_ = false;
  }
  const Vec7 r_obs = cfg_.safety.observer_gain_per_s * (p - obs_p0_ - obs_integral_);
  const Vec7 mdot_dq = ((m_link - m_link_prev_) / dt) * meas_.dq;
  obs_integral_ += (meas_.tau_J + mdot_dq - robot_->bias() + r_obs) * dt;
  m_link_prev_ = m_link;
  meas_.tau_ext_hat = r_obs;
  // External wrench at the end effector from tau_ext_hat: least squares J^T F = tau_ext_hat.
  const control::Jacobian& jac = robot_->jacobian();
  Eigen::Matrix<double, 6, 6> jjt = jac * jac.transpose();
  jjt.diagonal().array() += 1e-9;
  meas_.wrench_ext_hat = jjt.ldlt().solve(jac * r_obs);
}

bool Testbed::nominal_thresholds_apply() const noexcept {
  const SafetyConfig& s = cfg_.safety;
  switch (s.threshold_rule) {
    case ThresholdRule::acceleration: return false;
    case ThresholdRule::nominal: return true;
    case ThresholdRule::motion: break;
  }
  const double acc = ((meas_.dq - dq_prev_) / cfg_.control_dt_s).cwiseAbs().maxCoeff();
  return acc <= s.motion_accel_threshold_radps2;
}

void Testbed::record_peaks(const Vec7& tau_thr, const Eigen::Matrix<double, 6, 1>& w_thr) noexcept {
  const SafetyConfig& s = cfg_.safety;
  for (int k = 0; k < 3; ++k) {
    const double r = std::abs(meas_.wrench_ext_hat(k)) / w_thr(k);
    if (r > peaks_.cartesian_force_ratio) {
      peaks_.cartesian_force_ratio = r;
      peaks_.cartesian_force_N = std::abs(meas_.wrench_ext_hat(k));
    }
    peaks_.cartesian_torque_ratio = std::max(peaks_.cartesian_torque_ratio, std::abs(meas_.wrench_ext_hat(3 + k)) / w_thr(3 + k));
  }
  for (int i = 0; i < kArm; ++i) {
    const double r = std::abs(meas_.tau_ext_hat(i)) / tau_thr(i);
    if (r > peaks_.joint_torque_ratio) {
      peaks_.joint_torque_ratio = r;
      peaks_.joint_torque_joint = i + 1;
    }
    peaks_.joint_velocity_ratio = std::max(peaks_.joint_velocity_ratio, std::abs(meas_.dq(i)) / s.dq_max_radps(i));
    peaks_.link_torque_ratio = std::max(peaks_.link_torque_ratio, std::abs(meas_.tau_J(i)) / s.tau_max_Nm(i));
  }
  const control::Vec6& v = robot_->catch_velocity();
  peaks_.ee_speed_ratio = std::max(peaks_.ee_speed_ratio, v.head<3>().norm() / s.ee_lin_vel_max_mps);
  peaks_.ee_angular_speed_ratio = std::max(peaks_.ee_angular_speed_ratio, v.tail<3>().norm() / s.ee_ang_vel_max_radps);
}

void Testbed::check_measured_limits() noexcept {
  const SafetyConfig& s = cfg_.safety;
  for (int i = 0; i < kArm; ++i)
    if (std::abs(meas_.tau_J(i)) > s.tau_max_Nm(i))
      return lock("tau_j_range_violation", i, std::abs(meas_.tau_J(i)), s.tau_max_Nm(i), "link-side torque [Nm]");
  const bool nominal = nominal_thresholds_apply();
  const Vec7& tau_thr = nominal ? s.collision_torque_nominal_Nm : s.collision_torque_Nm;
  const Eigen::Matrix<double, 6, 1>& w_thr = nominal ? s.collision_wrench_nominal : s.collision_wrench;
  record_peaks(tau_thr, w_thr);
  for (int i = 0; i < kArm; ++i)
    if (std::abs(meas_.tau_ext_hat(i)) > tau_thr(i))
      return lock("joint_reflex", i, std::abs(meas_.tau_ext_hat(i)), tau_thr(i), "external torque [Nm]");
  static const char* axes[6] = {"Fx [N]", "Fy [N]", "Fz [N]", "Mx [Nm]", "My [Nm]", "Mz [Nm]"};
  for (int k = 0; k < 6; ++k)
    if (std::abs(meas_.wrench_ext_hat(k)) > w_thr(k))
      return lock("cartesian_reflex", -1, std::abs(meas_.wrench_ext_hat(k)), w_thr(k), axes[k]);
  for (int i = 0; i < kArm; ++i)
    if (std::abs(meas_.dq(i)) > s.dq_max_radps(i))
      return lock("joint_velocity_violation", i, std::abs(meas_.dq(i)), s.dq_max_radps(i), "velocity [rad/s]");
  const control::Vec6& v = robot_->catch_velocity();
  if (v.head<3>().norm() > s.ee_lin_vel_max_mps)
    return lock("cartesian_velocity_violation", -1, v.head<3>().norm(), s.ee_lin_vel_max_mps, "EE speed [m/s]");
  if (v.tail<3>().norm() > s.ee_ang_vel_max_radps)
    return lock("cartesian_velocity_violation", -1, v.tail<3>().norm(), s.ee_ang_vel_max_radps, "EE angular speed [rad/s]");
}

StepStatus Testbed::step(const Vec7& tau_cmd) noexcept {
  if (sim_error_[0] != 0) return StepStatus::sim_error;
  try {
    const SafetyConfig& s = cfg_.safety;
    const double dt = cfg_.control_dt_s;
    if (!safety_.locked) {
      // What libfranka and the robot do with a torque command: the user torque excludes gravity
      // (the robot adds it), libfranka low-passes it and limits its rate, the robot checks the rate.
      const Vec7& g = robot_->gravity();
      if (!tau_cmd.allFinite()) {
        lock("invalid_command", -1, 0.0, 0.0, "commanded torque is not finite");
      } else {
        Vec7 u = tau_cmd - g;
        if (s.command_cutoff_hz > 0.0 && s.command_cutoff_hz < 1000.0) {
          const double a = dt / (dt + 1.0 / (2.0 * kPi * s.command_cutoff_hz));
          u = a * u + (1.0 - a) * u_prev_;
        }
        if (s.limit_rate)
          for (int i = 0; i < kArm; ++i) {
            const double du = s.tau_rate_max_Nm_per_s(i) * dt;
            u(i) = std::clamp(u(i), u_prev_(i) - du, u_prev_(i) + du);
          }
        if (s.enabled)
          for (int i = 0; i < kArm; ++i) {
            const double rate = std::abs(u(i) - u_prev_(i)) / dt;
            if (rate > s.tau_rate_max_Nm_per_s(i) * (1.0 + 1e-9)) {
              lock("controller_torque_discontinuity", i, rate, s.tau_rate_max_Nm_per_s(i), "torque rate [Nm/s]");
              break;
            }
          }
        const Vec7 tau = u + g;
        if (s.enabled && s.lock_on_commanded_torque_limit && !safety_.locked)
          for (int i = 0; i < kArm; ++i)
            if (std::abs(tau(i)) > s.tau_max_Nm(i)) {
              lock("commanded_torque_limit", i, std::abs(tau(i)), s.tau_max_Nm(i), "commanded torque [Nm]");
              break;
            }
        if (!safety_.locked) {
          for (int i = 0; i < kArm; ++i) {
            const double lo = m_->actuator_ctrlrange[2 * i], hi = m_->actuator_ctrlrange[2 * i + 1];
            tau_applied_(i) = std::clamp(tau(i), lo, hi);  // the motors saturate
          }
          u_prev_ = u;
        }
      }
    }
    if (safety_.locked) tau_applied_ = robot_->gravity();  // brakes (state frozen) + holding torque
    for (int i = 0; i < kArm; ++i) d_->ctrl[i] = tau_applied_(i);

    for (int k = 0; k < substeps_; ++k) {
      physics_substep();
      const int bad[] = {mjWARN_BADQACC, mjWARN_BADQVEL, mjWARN_BADQPOS, mjWARN_CONTACTFULL, mjWARN_CNSTRFULL, mjWARN_INERTIA};
      for (int w : bad)
        if (d_->warning[w].number > 0) {
          std::snprintf(sim_error_.data(), sim_error_.size(), "MuJoCo warning %d at t = %.6f s: %s", w, d_->time,
                        g_last_warning[0] ? g_last_warning : "(no text)");
          read_sensors();
          return StepStatus::sim_error;
        }
    }
    dq_prev_ = meas_.dq;
    read_sensors();
    if (s.enabled && !safety_.locked) check_measured_limits();
    return safety_.locked ? StepStatus::safety_lock : StepStatus::ok;
  } catch (const std::exception& e) {
    std::snprintf(sim_error_.data(), sim_error_.size(), "%s", e.what());
    return StepStatus::sim_error;
  } catch (...) {
    std::snprintf(sim_error_.data(), sim_error_.size(), "unknown exception in Testbed::step");
    return StepStatus::sim_error;
  }
}

bool Testbed::ball_touches_basket() const noexcept {
  for (int c = 0; c < d_->ncon; ++c) {
    const mjContact& con = d_->contact[c];
    const int other = con.geom1 == ball_geom_ ? con.geom2 : (con.geom2 == ball_geom_ ? con.geom1 : -1);
    if (other >= 0 && m_->geom_bodyid[other] == basket_body_ && con.dist <= 0.0) return true;
  }
  return false;
}

double CameraInfo::focal_px() const noexcept {
  return 0.5 * height / std::tan(0.5 * fovy_deg * M_PI / 180.0);
}

CameraInfo Testbed::camera(const std::string& name) const {
  const int id = mj_name2id(m_, mjOBJ_CAMERA, name.c_str());
  if (id < 0) throw ConfigError(ErrorSite::in_file(cfg_.model_file, "camera"), "no camera named '" + name + "'");
  if (m_->cam_bodyid[id] != 0) throw ConfigError("camera '" + name + "'", "is not fixed to the world");
  CameraInfo c;
  for (int i = 0; i < 3; ++i) c.position(i) = m_->cam_pos[3 * id + i];
  const mjtNum* q = m_->cam_quat + 4 * id;
  c.R_world_camera = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  c.fovy_deg = m_->cam_fovy[id];
  c.width = m_->vis.global.offwidth;
  c.height = m_->vis.global.offheight;
  return c;
}

Truth Testbed::truth() const noexcept {
  Truth t;
  t.t_s = d_->time;
  t.ball_pos_m = Eigen::Vector3d(d_->qpos[ball_qpos_], d_->qpos[ball_qpos_ + 1], d_->qpos[ball_qpos_ + 2]);
  t.ball_vel_mps = Eigen::Vector3d(d_->qvel[ball_dof_], d_->qvel[ball_dof_ + 1], d_->qvel[ball_dof_ + 2]);
  t.catch_pos_m = robot_->catch_position();
  t.catch_vel_mps = robot_->catch_velocity().head<3>();
  t.catch_quat = Eigen::Quaterniond(robot_->catch_rotation());
  t.in_contact = ball_touches_basket();
  t.tau_applied_Nm = tau_applied_;
  return t;
}

}  // namespace imacatch::sim
