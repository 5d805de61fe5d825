#pragma once
// The simulated lab (issue 2): MuJoCo 2.2.2 plant of the Panda with the basket on an F/T sensor,
// the 0.1 kg ball, and a model of the real robot's safety reflexes. It stands where the real
// robot stands in the 1 kHz loop: measure() -> controller -> step(tau).
#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <mujoco/mujoco.h>

#include "imacatch/model/mujoco_robot_model.hpp"
#include "imacatch/sim/sensor_filter.hpp"

namespace imacatch::sim {

using Vec7 = Eigen::Matrix<double, 7, 1>;

// Restitution of the ball/basket contact (hard 3D-printed plastic ball on a hard 3D-printed
// basket): e = 0.6. The paper gives no value and the lab's parts were not measured; this is an
// assumption: infilled hard prints are stiff but lossy (porous infill, layer interfaces), so a
// ball-on-plate rebound well below that of hollow celluloid (~0.9) or steel on steel, and well
// above that of soft polymers, is expected; 0.6 is the value DESIGN.md's rigid-body probe used,
// which makes its impulse figures (0.39 N s at 2.5 m/s) comparable. Sweep it (BallConfig).
inline constexpr double kDefaultRestitution = 0.6;

// Direct ("negative") MuJoCo solref for a ball contact with restitution e and stiffness k
// (N/m per kg of effective mass): {-k, -2 zeta sqrt(k)}. zeta is the damping ratio whose
// unilateral spring-damper (it opens when the contact force reaches zero, as MuJoCo's does)
// rebounds with e. k = 1e6: e = 0.3 -> zeta 0.497 (solref -1e6 -994.5), e = 0.6 -> 0.181
// (-1e6 -361.7), e = 0.8 -> 0.074 (-1e6 -148.7). The two-sided formula of DESIGN.md,
// zeta = -ln e / sqrt(pi^2 + ln^2 e), under-damps: it gave e = 0.64 for 0.6 and 0.40 for 0.3.
// Throws ConfigError unless 0 < e < 1 and k > 0.
std::array<double, 2> restitution_solref(double restitution, double stiffness);
// Rebound speed ratio of that unilateral spring-damper for damping ratio zeta (exposed for tests).
double unilateral_restitution(double zeta);

struct BallConfig {
  double mass_kg = 0.1;        // paper: 0.1 kg
  double radius_m = 0.031;     // paper: diameter 62 mm
  double restitution = kDefaultRestitution;
  // Contact stiffness k of the ball contacts (N/m per kg). 1e6 with the 0.25 ms physics step:
  // sqrt(k) dt = 0.25 (DESIGN.md: k = 1e6 needs a sub-ms step). Measured on the braked basket:
  // peak contact force 157 N at 1.98 m/s, 181..197 N at 2.43 m/s (spread = impact phase).
  double contact_stiffness = 1e6;
  double friction = 0.4;       // sliding friction, plastic on plastic
  Eigen::Vector3d position_m{0.45, 0.0, 0.67};   // release position (1-D drop: z = 0.67 m)
  Eigen::Vector3d velocity_mps{0.0, 0.0, 0.0};   // release velocity (throws)
  double release_time_s = 0.0;  // the ball is held fixed (frozen) at position_m until then
};

struct ForceSensorConfig {
  double noise_force_N = 0.0;     // std. dev. of white Gaussian noise per axis (sensor frame)
  double noise_torque_Nm = 0.0;
  double bandwidth_hz = 0.0;      // extra first-order low-pass at the 1 kHz sample rate; 0 = none
  // The sensor's own anti-alias filter on the raw signal, at the physics rate (before the 1 kHz
  // sampling). ATI's F/T electronics sample the gauges at kHz rates and low-pass them with a
  // selectable filter; which one the paper's lab used is not published. Default: none (the
  // scenario layer sets the identified one, experiment/scenario.hpp TestbedScenario).
  LowPassConfig anti_alias{};
  std::uint64_t seed = 1;
};

// The basket's geometry and rolling behaviour (the paper shows a flat 3-D-printed basket and
// gives no dimensions). The model file's plate is 0.16 m square with a 1 cm rim; these override
// the plate's half size and the rim's height at load time (masses are kept: the basket's 0.47 kg
// with the sensor is the paper's number).
struct BasketConfig {
  double half_size_m = 0.08;       // plate half side (model file)
  double rim_height_m = 0.01;      // rim height above the plate (model file)
  // Rolling resistance of the ball on the basket: MuJoCo's rolling friction coefficient (m, the
  // lever arm of the resisting torque); > 0 switches the ball's contacts to condim 6.
  double rolling_resistance_m = 0.0;
};

// Which of libfranka's collision-threshold sets the reflexes compare against
// (setCollisionBehavior takes an "acceleration" set and a "nominal" set; Franka does not publish
// when the robot counts as accelerating).
enum class ThresholdRule {
  acceleration,  // always the acceleration set (the testbed's historical behaviour)
  nominal,       // always the nominal set
  motion,        // the acceleration set while max_i |q̈_i| > motion_accel_threshold, else nominal
};

// The real robot's safety behaviour (PANDA.md "Safety behaviour"). Sources next to each number.
struct SafetyConfig {
  bool enabled = true;
  // tau_j_range_violation: measured link-side joint torque |tau_J| above the joint torque limits.
  // PANDA.md limits table (tau_max).
  Vec7 tau_max_Nm = (Vec7() << 87, 87, 87, 87, 12, 12, 12).finished();
  // controller_torque_discontinuity: commanded torque rate above 1000 N m/s (PANDA.md, and
  // libfranka rate_limiting.h kMaxTorqueRate), checked on the torque the robot receives
  // (user torque without gravity, after libfranka's filter and rate limiter).
  Vec7 tau_rate_max_Nm_per_s = Vec7::Constant(1000.0);
  // libfranka Robot::control(..., limit_rate = true, cutoff_frequency = kDefaultCutoffFrequency
  // = 100 Hz): by default libfranka low-passes the user torque and then clips its rate to
  // kMaxTorqueRate, so a torque-controlled robot never sees a rate violation. Both are modelled
  // and on by default; cutoff >= 1000 Hz (libfranka kMaxCutoffFrequency) or 0 disables the filter.
  bool limit_rate = true;
  double command_cutoff_hz = 100.0;
  // Optional: lock if a commanded torque (with gravity) exceeds tau_max. libfranka documents no
  // such error, so by default the testbed saturates the command at the motor limits
  // (ctrlrange) and lets the measured signals (velocities, tau_J, reflexes) decide.
  bool lock_on_commanded_torque_limit = false;
  // joint_reflex: |tau_ext_hat| above the upper collision thresholds. libfranka examples
  // (setDefaultBehavior / setCollisionBehavior, PANDA.md): upper torque thresholds 20 N m per
  // joint "while accelerating" (10 N m "nominal"; which phase the robot is in is not public, the
  // testbed uses the 20 N m set, as issue 2 asks).
  Vec7 collision_torque_Nm = Vec7::Constant(20.0);
  // cartesian_reflex: |F_ext_hat| components at the end effector above 20 N (forces) / 20 N m
  // (torques): libfranka examples upper force thresholds {20, 20, 20, 20, 20, 20} (PANDA.md).
  Eigen::Matrix<double, 6, 1> collision_wrench = Eigen::Matrix<double, 6, 1>::Constant(20.0);
  // libfranka examples' "nominal" sets (upper thresholds 10 N m per joint, 10 N / 10 N m at the
  // EE, PANDA.md), used by ThresholdRule::nominal and ::motion.
  Vec7 collision_torque_nominal_Nm = Vec7::Constant(10.0);
  Eigen::Matrix<double, 6, 1> collision_wrench_nominal = Eigen::Matrix<double, 6, 1>::Constant(10.0);
  ThresholdRule threshold_rule = ThresholdRule::acceleration;
  double motion_accel_threshold_radps2 = 1.0;  // ThresholdRule::motion (finite-difference q̈)
  // Range of the link-side torque sensors: |tau_J| readings clip at it (0 = unlimited; Franka
  // publishes no range, the reading is trusted up to tau_max where the robot locks anyway).
  double torque_sensor_range_Nm = 0.0;
  // The robot's external torque estimate: generalized-momentum observer (De Luca & Mattone 2003;
  // the scheme of Haddadin et al. 2017 "Robot collisions: a survey") on the link-side torque
  // sensors and the robot's own model (arm + configured 0.47 kg end effector, no ball).
  // First-order response with gain K_O (1/s). Franka does not publish the filter of
  // tau_ext_hat_filtered; 100 1/s (time constant 10 ms, -3 dB at 16 Hz) is the testbed's
  // assumption, reported next to the outcome (tests/sim: drop onto the held basket).
  double observer_gain_per_s = 100.0;
  // joint_velocity_violation: PANDA.md q_dot_max (libfranka kSoftMaxJointVelocity; libfranka 0.9
  // kMaxJointVelocity is 10 % higher: 2.3925 / 2.871).
  Vec7 dq_max_radps = (Vec7() << 2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61).finished();
  // cartesian_velocity_violation at the end effector: PANDA.md 1.7 m/s, 2.5 rad/s.
  double ee_lin_vel_max_mps = 1.7;
  double ee_ang_vel_max_radps = 2.5;
};

struct TestbedConfig {
  std::string model_file = std::string(IMACATCH_MODEL_DIR) + "/panda_basket.xml";
  double control_dt_s = 0.001;
  // Physics step override (s); 0 = the model's (0.25 ms). control_dt_s must be a multiple of it.
  double physics_dt_s = 0.0;
  // Found offline (tests/sim/find_q0.cpp, tool sim_find_q0; checked by the test
  // Testbed.Q0PutsTheHorizontalBasketAtTheStartPoint): catching point at (0.45, 0, 0.47) m,
  // basket normal = world +z (basket yaw 90.9 deg about z), >= 0.6 rad from every joint limit,
  // manipulability sqrt(det(J J^T)) = 0.059, and the same orientation stays reachable straight
  // down to z = 0.22 m (0.35 m catch height - 0.13 m d_lim) with >= 0.38 rad limit margin and
  // manipulability >= 0.058. Elbow at z = 0.51 m, wrist (links 5-7) at 0.34 m, under the basket.
  Vec7 q0 = (Vec7() << 1.609690, -0.948165, -1.669117, -2.462592, 1.930682, 1.042681, 0.0).finished();
  // Optional joint friction of Gaz et al. 2019 (PANDA.md), applied on the motor side (before the
  // link-side torque sensors) and NOT compensated by the testbed. Off by default: the real robot
  // adds its own friction compensation to commanded torques, so the residual is unknown.
  bool gaz_friction = false;
  BallConfig ball;
  BasketConfig basket;
  ForceSensorConfig ft;
  SafetyConfig safety;
};

// What a controller may read at time t_s. q, dq are the state at t_s; tau_J, the F/T reading
// and everything derived from them are MuJoCo's values of the last physics substep, i.e. they
// belong to t_s - 0.25 ms (a one-substep sensor latency; MuJoCo's sensors after mj_step belong
// to the start of that step).
struct Measurements {
  double t_s = 0.0;
  Vec7 q = Vec7::Zero(), dq = Vec7::Zero();
  Vec7 tau_J = Vec7::Zero();        // link-side joint torque sensors (N m)
  Vec7 tau_ext_hat = Vec7::Zero();  // the robot's own external-torque estimate (N m)
  Eigen::Matrix<double, 6, 1> wrench_ext_hat = Eigen::Matrix<double, 6, 1>::Zero();  // at EE, world
  // F/T reading (after noise and low-pass): force/torque the robot side exerts on the basket,
  // torque about the sensor's measuring point. At rest: + (basket part below the sensor + ball)
  // weight along world +z.
  Eigen::Vector3d force_world_N = Eigen::Vector3d::Zero(), torque_world_Nm = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_sensor_N = Eigen::Vector3d::Zero(), torque_sensor_Nm = Eigen::Vector3d::Zero();
};

struct Truth {
  double t_s = 0.0;
  Eigen::Vector3d ball_pos_m, ball_vel_mps, catch_pos_m, catch_vel_mps;
  Eigen::Quaterniond catch_quat;
  bool in_contact = false;  // the ball touches the basket
  Vec7 tau_applied_Nm;      // joint torque the motors applied (after filter, rate limit, saturation)
};

enum class StepStatus { ok, safety_lock, sim_error };

// Once locked, the robot stays locked until reset(): the arm is braked (its qpos/qvel are frozen
// at the lock configuration every physics substep; the ball keeps moving physically) and
// step() returns safety_lock. Reason names follow libfranka's error flags
// (tau_j_range_violation, controller_torque_discontinuity, joint_reflex, cartesian_reflex,
// joint_velocity_violation, cartesian_velocity_violation) plus commanded_torque_limit,
// invalid_command and brakes (engage_brakes()).
// A camera of the MJCF (its pose at the model's reference configuration; world-fixed cameras
// only). MuJoCo's camera frame: x right, y up, the camera looks along -z. The image size is the
// model's offscreen size (<visual><global offwidth offheight>).
struct CameraInfo {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_world_camera = Eigen::Matrix3d::Identity();  // columns: camera x, y, z in world
  double fovy_deg = 45.0;
  int width = 640, height = 480;
  double focal_px() const noexcept;  // vertical focal length in pixels
};

// The largest value each safety signal reached relative to its threshold (signal / threshold,
// over the unlocked ticks since reset): the margins behind a lock/no-lock outcome (issue 13).
struct SafetyPeaks {
  double cartesian_force_ratio = 0.0;  // max_k |F_ext_hat_k| / threshold (forces, k = x, y, z)
  double cartesian_force_N = 0.0;      // the |F_ext_hat_k| at that peak
  double cartesian_torque_ratio = 0.0;
  double joint_torque_ratio = 0.0;     // max_i |tau_ext_hat_i| / threshold_i
  int joint_torque_joint = -1;         // 1-based
  double joint_velocity_ratio = 0.0;   // max_i |dq_i| / dq_max_i
  double link_torque_ratio = 0.0;      // max_i |tau_J_i| / tau_max_i
  double ee_speed_ratio = 0.0;         // |v_EE| / ee_lin_vel_max_mps
  double ee_angular_speed_ratio = 0.0; // |omega_EE| / ee_ang_vel_max_radps
};

struct SafetyState {
  bool locked = false;
  std::string reason;  // e.g. "joint_reflex: joint 5 external torque 23.1 Nm > 20 Nm"
  double t_lock_s = -1;
};

class Testbed {
public:
  explicit Testbed(const TestbedConfig& cfg);
  ~Testbed();
  Testbed(const Testbed&) = delete;
  Testbed& operator=(const Testbed&) = delete;

  void reset();
  const Measurements& measure() const noexcept { return meas_; }
  StepStatus step(const Vec7& tau_cmd) noexcept;
  Truth truth() const noexcept;
  const SafetyState& safety() const noexcept { return safety_; }
  const SafetyPeaks& safety_peaks() const noexcept { return peaks_; }
  double time() const noexcept { return meas_.t_s; }
  const mjModel* model() const noexcept { return m_; }
  std::string sim_error() const;

  // Extras (tests, tools).
  const TestbedConfig& config() const noexcept { return cfg_; }
  const mjData* data() const noexcept { return d_; }
  int physics_substeps() const noexcept { return substeps_; }
  // Engage the brakes now (as a safety lock would), e.g. to use the basket as a fixed plate.
  void engage_brakes(const char* reason) noexcept;
  // Throws ConfigError naming the camera if the model has none of that name.
  CameraInfo camera(const std::string& name) const;
  // Peak |F| of the raw (noise-free, unfiltered) F/T reading over all physics substeps since reset.
  double peak_raw_force_N() const noexcept { return peak_raw_force_; }
  // The robot's own model (arm + end effector), as used for gravity and the observer.
  const model::MujocoRobotModel& robot_model() const noexcept { return *robot_; }

private:
  void physics_substep() noexcept;
  void hold_ball() noexcept;
  void apply_brakes() noexcept;
  void read_sensors() noexcept;
  void check_measured_limits() noexcept;
  void lock(const char* kind, int joint, double value, double limit, const char* what) noexcept;
  bool ball_touches_basket() const noexcept;
  void find_model_parts();
  void configure_physics();
  void configure_ball_contacts();
  void shape_basket();
  bool nominal_thresholds_apply() const noexcept;

  TestbedConfig cfg_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  std::unique_ptr<model::MujocoRobotModel> robot_;
  int substeps_ = 1;
  int ball_body_ = -1, ball_geom_ = -1, ball_qpos_ = -1, ball_dof_ = -1;
  int basket_body_ = -1, ft_site_ = -1, catch_site_ = -1;
  int force_adr_ = -1, torque_adr_ = -1;
  std::array<int, 7> arm_body_{};
  bool released_ = false;

  Measurements meas_;
  SafetyState safety_;
  SafetyPeaks peaks_;
  void record_peaks(const Vec7& tau_thr, const Eigen::Matrix<double, 6, 1>& w_thr) noexcept;
  Vec7 q_lock_ = Vec7::Zero();
  Vec7 u_prev_ = Vec7::Zero();      // last user torque (without gravity) the robot received
  Vec7 tau_applied_ = Vec7::Zero();
  // Momentum observer state.
  Vec7 obs_integral_ = Vec7::Zero(), obs_p0_ = Vec7::Zero();
  control::Mat7 m_link_prev_ = control::Mat7::Zero();
  bool obs_first_ = true;
  Vec7 dq_prev_ = Vec7::Zero();  // for the motion threshold rule
  // F/T anti-alias filter (physics rate), extra filter and noise.
  LowPass6 anti_alias_;
  Eigen::Vector3d ft_f_filt_ = Eigen::Vector3d::Zero(), ft_t_filt_ = Eigen::Vector3d::Zero();
  bool ft_first_ = true;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  double peak_raw_force_ = 0.0;
  std::array<char, 512> sim_error_{};
};

}  // namespace imacatch::sim
