#pragma once
// The HQP catching controller (paper sec:method_hqp + sec:jic), one 1 kHz tick:
//
//   model      update the robot model at the measured (q, dq)
//   clik       level 1: eq:min_kyn_clik (6 rows)
//   dim        level 2 (stack built with DIM): eq:min_mi_index row + damping (dim_task.hpp)
//   limits     eq:qp_constraints as one box on qdot, shared by all levels (joint_limits.hpp)
//   solve      strict-priority HQP (imacatch::qp::HierarchicalQp), last level |qdot|^2
//   integrate  q* = q*_prev + qdot* dt, then anti-windup (below)
//   impedance  tau = K_d (qdot* - qdot) + K_p (q* - q) + C + g   (eq:joint_imp_ctrl)
//   saturate   |tau| <= tau_max (PANDA.md); a clamp is reported (torque_saturated), never silent
//
// Anti-windup (ours; the paper integrates q* open loop). The CLIK closes on the *measured* pose
// while eq:qp_constraints and the integration run on the previous *optimum* (q*, qdot*). When the
// arm cannot follow (a joint torque-limited, an impact pushing the basket), the CLIK keeps asking
// for velocity, q* runs ahead of q, and the impedance spring K_q (q* - q) grows without bound: on
// the 1-D drop with VM-K_H joint 3's q* ran 0.092 rad ahead (276 N m of spring on an 87 N m joint).
// The reference state is kept inside a band about the measured state (integrator clamping, the
// back-calculation form of anti-windup for an integrator behind a saturating actuator), per joint:
//   position   q*_i = q*_prev,i + qdot*_i dt, then clamped to q_i +- e_max_i, e_max_i =
//              spring_torque_fraction * tau_max_i / K_q,i (0.5 * 87 / 3000 = 14.5 mrad on joints
//              1-3; 2.4-3 mrad on 5-7);
//   velocity   the next tick's acceleration rows are taken about qdot*_i clamped to
//              qdot_i +- v_max_i, v_max_i = damping_torque_fraction * tau_max_i / K_d,i (and to
//              the position and velocity rows at q*).
// So the spring never pulls with more than its share of tau_max, and the damper's reference is
// never more than v_max (plus one tick of the acceleration box) from the measured velocity,
// whatever the arm does. One exception: a joint rebounding from its position box -- q*_prev
// within dq_lim^2 / (2 ddq_lim) of its nearer limit (the distance the box needs to stop the joint
// from its velocity limit: 0.10 rad on joint 1, 0.20 on joint 2) and the arm moving away from
// that limit. Its reference is integrated conditionally (a new value only if it stays within the
// bound or does not widen the gap, else the old one), so it stays where the box holds it. A band
// would let the reference give way to the rebound, and the QP, still asking for the limit,
// re-accelerates it into the limit with the arm behind it
// (HqpController.JointLimitsHoldWhenTheReferenceAsksForMore: joint 1 then passes its end stop by
// 4 mrad). Elsewhere the band's reference velocity is also clamped to the position and velocity
// rows at q* (the braking speed), so the band never speeds the reference into a limit.
// Everywhere else the conditional rule is what failed: on a 3-D throw caught at a stretched pose
// (throw-3d seed 34) joint 3 was driven at -0.5 rad/s through the inertial coupling while its
// frozen reference velocity stayed at +0.15 rad/s, the damper asked for 155 * 0.65 = 100 N m, the
// command sat on the 87 N m clamp for 203 ticks and the self-motion grew into a joint-velocity
// lock; with the band: 0 clamped ticks, caught.
// Within the band (normal tracking) the controller is exactly the paper's. Why not
// take the boxes about the measured state always: that feeds the sensor's noise and the
// impact's velocity jump straight into the box, and detaches q* from the paper's formulation
// during ordinary tracking, where there is nothing to wind up.
//
// Stack: without DIM  CLIK > regularisation |qdot|^2 (N_p = 2);
//        with DIM     CLIK > [DIM row + lambda |qdot|^2]  (N_p = 2, as the paper's "When RMM is
//        active, the number of layers ... is N_p = 2"): the damping rows of the DIM level are the
//        regularisation (its optimum is unique, a separate |qdot|^2 level would change nothing);
//        on ticks with DIM disabled that level holds |qdot|^2 alone. With the pure paper row
//        (dim_task.gain = 0) a separate regularisation level is added (N_p = 3).
//
// Model and workspace apart: everything is allocated in the constructor; update() does not
// allocate, throw or log and returns a status. The controller keeps references to two robot
// models: `model` (updated every tick at the measurement, used by CLIK and the impedance) and,
// for DIM, `dim_scratch` (a second instance, e.g. another MujocoRobotModel on the same mjModel),
// used only for the finite-difference gradient, so the first one is never disturbed.
#include <string>

#include <Eigen/Core>

#include "imacatch/control/cartesian_reference.hpp"
#include "imacatch/control/clik_task.hpp"
#include "imacatch/control/dim_task.hpp"
#include "imacatch/control/joint_impedance.hpp"
#include "imacatch/control/joint_limits.hpp"
#include "imacatch/control/robot_model.hpp"
#include "imacatch/qp/hqp.hpp"

namespace imacatch::control {

struct HqpControllerConfig {
  double dt_s = 0.001;                 // control period (paper: 1 kHz)
  bool dim = false;                    // build the DIM level (method suffix "-DIM")
  DimTaskConfig dim_task{};
  JointLimitsConfig limits{};
  JointImpedanceConfig impedance{};    // libfranka example joint stiffness, critically damped
  double regularisation_weight = 1.0;  // last level |w qdot|^2 (its scale does not matter alone)
  double velocity_feedforward = 0.0;   // ClikTask: 0 = eq:min_kyn_clik as written
  // ClikTask speed caps on the level-1 twist (m/s, rad/s); infinity = none (eq:min_kyn_clik).
  double clik_linear_speed_max = ClikTask::kNoCap;
  double clik_angular_speed_max = ClikTask::kNoCap;
  qp::DenseQpSettings qp = qp::hqp_settings();
  // Anti-windup (header). Torque limits: PANDA.md tau_max.
  Vec7 tau_max_Nm = (Vec7() << 87, 87, 87, 87, 12, 12, 12).finished();
  bool anti_windup = true;
  double spring_torque_fraction = 0.5;   // share of tau_max the spring K_q (q* - q) may use
  double damping_torque_fraction = 0.25; // share of tau_max the damper K_d (qdot* - qdot) may use
  // box_limited: the CLIK level's residual |J qdot* - rhs| above this (m/s, rad/s).
  double box_limited_residual = 1e-3;
};

// One status per tick, the most severe first when several apply: qp_failed, qp_partial,
// invalid_input, torque_saturated, box_limited, limits_recovery, dim_singular, ok. The two flags
// of ControllerDiagnostics (box_limited, torque_saturated) are set independently.
enum class ControllerStatus {
  ok,
  box_limited,      // the joint box kept the CLIK from its target (residual > box_limited_residual)
  torque_saturated, // the impedance torque exceeded tau_max and was clamped
  limits_recovery,  // the plain box of eq:qp_constraints was empty or the previous optimum outside
                    // it: braking / returning continuously (joint_limits.hpp)
  dim_singular,     // DIM could not be evaluated (singular J M^-1 J^T); DIM level off this tick
  qp_partial,       // a lower level failed: qdot* = the solution of the levels above it
  qp_failed,        // the CLIK level did not solve: qdot* = the box point nearest to 0
  invalid_input,    // non-finite measurement or reference: q* held, qdot* = 0, last torque kept
};

std::string to_string(ControllerStatus s);

struct ControllerDiagnostics {
  double clik_residual = 0.0;          // |J qdot* - rhs| of level 1 (HQP, before integration)
  Vec6 pose_error = Vec6::Zero();      // x_d - x_a (m, rad)
  Vec6 clik_rhs = Vec6::Zero();
  double w_fd = 0.0;                   // eq:dm_index at the measured q (every tick, DIM on or off)
  double m_u = 0.0;                    // eq:rmm_def (kg)
  bool dim_active = false;
  Vec7 grad_w = Vec7::Zero();
  qp::Status qp_status = qp::Status::not_solved;
  int qp_iterations = 0;
  int qp_failed_level = -1;
  double qp_time_s = 0.0;
  Vec7 lb = Vec7::Zero(), ub = Vec7::Zero();  // the shared box on qdot of this tick
  double objective = 0.0;              // what the redundancy level ascends: w_fd (DIM) or 1/m_u (RMM)
  bool box_limited = false;            // CLIK residual above box_limited_residual
  bool torque_saturated = false;       // |tau_i| > tau_max_i before the clamp
  bool windup_limited = false;         // an anti-windup bound moved q* or qdot*_prev this tick
  bool speed_capped = false;           // the CLIK twist was scaled to a speed cap this tick
  Vec7 tau_unclamped = Vec7::Zero();   // the impedance torque before the clamp
};

class HqpController {
public:
  // Throws ConfigError on a bad configuration, or if cfg.dim and dim_scratch is null
  // or the same object as model.
  HqpController(const HqpControllerConfig& cfg, RobotModel& model, RobotModel* dim_scratch = nullptr);

  // Start from the measured state: q*_prev = q, qdot*_prev = dq. Called by the first update()
  // if not called before. Real-time safe.
  void reset(const Vec7& q, const Vec7& dq) noexcept;

  ControllerStatus update(const Vec7& q, const Vec7& dq, const CartesianReference& ref) noexcept;
  // The same tick for a caller that has already updated `model` at (q, dq) this tick (the
  // catching pipeline: one model update per tick instead of two).
  ControllerStatus update_prepared(const Vec7& q, const Vec7& dq, const CartesianReference& ref) noexcept;

  const Vec7& q_star() const noexcept { return q_star_; }
  const Vec7& dq_star() const noexcept { return dq_star_; }
  const Vec7& torque() const noexcept { return tau_; }
  const ControllerDiagnostics& diagnostics() const noexcept { return diag_; }
  const HqpControllerConfig& config() const noexcept { return cfg_; }
  const JointLimits& limits() const noexcept { return limits_; }
  const RobotModel& model() const noexcept { return *model_; }
  JointImpedance& impedance() noexcept { return impedance_; }
  int levels() const noexcept { return stack_.levels(); }

private:
  bool accept_input(const Vec7& q, const Vec7& dq, const CartesianReference& ref) noexcept;
  ControllerStatus solve_tick(const Vec7& q, const Vec7& dq, const CartesianReference& ref) noexcept;
  // The stages of one tick, in data-flow order.
  void stage_clik(const CartesianReference& ref) noexcept;
  bool stage_dim(const Vec7& q, const CartesianReference& ref) noexcept;
  bool stage_limits() noexcept;
  void regularisation_only(qp::HqpLevel& l) noexcept;
  int stage_solve() noexcept;
  void stage_integrate(const Vec7& q, const Vec7& dq) noexcept;
  bool rebounding_from_position_box(int i, double dq_i) const noexcept;
  void stage_impedance(const Vec7& q, const Vec7& dq) noexcept;
  void stage_saturate() noexcept;
  ControllerStatus status_of(int solved, bool dim_ok, bool plain) const noexcept;

  HqpControllerConfig cfg_;
  RobotModel* model_;
  RobotModel* scratch_;
  ClikTask clik_;
  DynamicImpactMeasureTask dim_;
  JointLimits limits_;
  JointImpedance impedance_;
  qp::HierarchicalQp stack_;
  int dim_level_ = -1;
  int grad_cursor_ = 0;       // next gradient component (round-robin mode)
  bool grad_valid_ = false;   // grad_w holds a full gradient
  Eigen::Vector3d grad_u_ = Eigen::Vector3d::UnitZ();  // the u it was computed for

  bool started_ = false;
  Vec7 q_star_ = Vec7::Zero(), dq_star_ = Vec7::Zero();
  Vec7 q_prev_ = Vec7::Zero(), dq_prev_ = Vec7::Zero();
  Vec7 lb_ = Vec7::Zero(), ub_ = Vec7::Zero();
  Vec7 tau_ = Vec7::Zero();
  ControllerDiagnostics diag_;
};

}  // namespace imacatch::control
