#pragma once
// Dynamic Impact Measure task (paper sec:mrm): maximise
//
//   w_fd(q) = u^T J^+T M M^T J^+ u                                            (eq:dm_index)
//
// along the impact direction u (the object's velocity direction at the catching point; linear
// part, angular part zero), as the second level of the HQP through the Hessian-free form
//
//   min_qdot  1/2 dt^2 qdot^T grad_w grad_w^T qdot - w dt grad_w^T qdot      (eq:min_mi_index)
//
// Pseudo-inverse: a choice (DimInverse below; the paper says only "an appropriate choice"). The
// default is the dynamically consistent (inertia-weighted) one, J^+ = M^-1 J^T Lambda with
// Lambda = (J M^-1 J^T)^-1. Reason: an impulse
// F at the catching point changes the joint velocities by M^-1 J^T F and the catching-point twist
// by Lambda^-1 F, so the physical joint-velocity jump that goes with a unit twist jump u is
// exactly M^-1 J^T Lambda u (the Moore-Penrose J^+ u is the minimum-norm kinematic one, not what
// the dynamics produce on a redundant arm). Then M J^+ u = J^T Lambda u, and
//
//   w_fd = || J^T Lambda u ||^2
//
// is the squared norm of the joint impulse that a unit velocity jump along u costs: large w_fd =
// the arm is dynamically stiff along u (Walker: "stiff, as opposed to maneuverable").
//
// Reflected mass (eq:rmm_def), for logging and metrics: m_u = (u_v^T Lambda_v^-1 u_v)^-1 with
// Lambda_v^-1 = J_v M^-1 J_v^T (linear part) and |u_v| = 1.
//
// The least-squares row (derivation). 1/2 |dt grad_w^T qdot - w|^2
//   = 1/2 dt^2 qdot^T grad_w grad_w^T qdot - w dt grad_w^T qdot + w^2 / 2,
// i.e. eq:min_mi_index up to the constant w^2/2. So the DIM level is the row a = dt grad_w^T with
// rhs b = +w: its optimum asks for a first-order increase dt grad_w^T qdot = w > 0 of w_fd, i.e. it
// *maximises* w_fd (eq:max_wfd: min -w_fd); the sign of the linear term is what makes it ascend.
//
// Damping (our addition, documented): on a 7-DoF arm under a 6-D CLIK that row acts on a 1-D
// null space, and its target (doubling w every tick) is never reachable, so the pure row is a
// bang-bang law: the null-space velocity always sits on the edge of the joint box and never
// settles at the optimum (where grad_w^T n changes sign the arm swings through it at the
// acceleration limit, forever). The DIM level therefore also holds lambda |qdot|^2
// (Levenberg-Marquardt damping, rows sqrt(lambda) I, rhs 0), with lambda = dt w^2 / gain: far
// from the optimum it changes nothing (the row dominates), near it the null-space speed becomes
// gain * grad(ln w_fd) . n (rad/s), a gradient ascent that stops at the optimum. gain = 0 gives the
// pure row of the paper. The CLIK level above is untouched either way (strict hierarchy).
//
// Gradient: finite differences of w_fd over a *second* RobotModel instance (the scratch model),
// so the model state used by the other tasks is never disturbed; forward differences (7 model
// updates) by default, central (14) on request. MuJoCo 2.2.2 offers no derivative of M(q).
//
// The same level minimising the reflected mass instead (method suffix -RMM, ours): the paper says
// the level is "to instantaneously minimize the reflected mass at the EE" (eq:rmm_def) but writes
// the maximisation of eq:dm_index; with the dynamically consistent inverse w_fd = |J^T Lambda u|^2
// grows with Lambda, i.e. with the reflected mass, so the two readings pull opposite ways at the
// catching pose (README, DIM table). ImpactObjective::rmm ascends the inverse reflected mass
//   mu_u(q) = u_v^T Lambda_v^-1 u_v = u_v^T J_v M^-1 J_v^T u_v = 1 / m_u
// with the same row, damping and gradient machinery (maximising 1/m_u = minimising m_u; ln mu_u =
// -ln m_u, so the gain keeps its meaning: null-space speed = gain * d(ln(1/m_u))/ds).
//
// Real-time: everything below is allocation-free and noexcept.
#include <Eigen/Core>

#include "imacatch/control/robot_model.hpp"

namespace imacatch::control {

// The pseudo-inverse J^+ of eq:dm_index ("an appropriate choice", the paper says, after Walker
// 1994). Each is the weighted minimum-norm solution qdot of J qdot = u for a weight W, and w_fd =
// |M J^+ u|^2 is the squared joint momentum of that solution:
//   dynamic   W = M   (minimum kinetic energy: J^+ = M^-1 J^T Lambda, the dynamically consistent
//                      inverse) -> w_fd = |J^T Lambda u|^2. The default.
//   momentum  W = M^2 (minimum joint-momentum norm: J^+ = M^-2 J^T (J M^-2 J^T)^-1)
//                      -> w_fd = u^T (J M^-2 J^T)^-1 u, the inverse of the paper's own dynamic
//                      impact ellipsoid u^T J M^-2 J^T u <= 1 (eq:dyn_impact_ellipsoid) along u:
//                      the only choice for which eq:dm_index is "the DIM ... of the ellipsoid
//                      eq:dyn_impact_ellipsoid ... making explicit the impulse direction u".
//   kinematic W = I   (Moore-Penrose, minimum joint speed) -> w_fd = |M J^T (J J^T)^-1 u|^2.
enum class DimInverse { dynamic, momentum, kinematic };
// "dynamic" | "momentum" | "kinematic".
const char* to_string(DimInverse inverse) noexcept;

struct DimValue {
  double w_fd = 0.0;  // eq:dm_index
  double m_u = 0.0;   // eq:rmm_def (kg)
  bool ok = false;    // false: M or J M^-1 J^T not positive definite (singular arm), or u = 0
};

// w_fd (with the given pseudo-inverse) and m_u from a model already updated at the configuration
// of interest.
DimValue evaluate_dim(const RobotModel& model, const Eigen::Vector3d& u,
                      DimInverse inverse = DimInverse::dynamic) noexcept;

enum class ImpactObjective {
  dim,  // maximise w_fd (eq:dm_index, eq:max_wfd): the paper's level, method suffix -DIM
  rmm,  // minimise m_u (eq:rmm_def) by maximising 1/m_u: method suffix -RMM
};
// The quantity the level ascends: w_fd (dim) or 1/m_u (rmm); NaN if v is not ok.
double objective_value(const DimValue& v, ImpactObjective objective) noexcept;

struct DimTaskConfig {
  ImpactObjective objective = ImpactObjective::dim;
  DimInverse inverse = DimInverse::dynamic;  // the J^+ of eq:dm_index (objective dim)
  // RMM: use the robot model's analytic gradient of 1/m_u (RobotModel::
  // inverse_reflected_mass_gradient) when it provides one; finite differences otherwise.
  bool analytic_gradient = true;
  // Null-space gradient-ascent gain near the optimum (rad^2/s): null-space speed =
  // gain * d(ln w_fd)/ds. 0 = the paper's pure row (bang-bang, see above). Default 20: measured
  // at q0 (u = -z), w_fd rises by ~10 % within 1 s with the CLIK untouched; 10 barely moves the
  // arm, 50 and the pure row (0) drive it into its joint limits within 1 s (report).
  double gain = 20.0;
  double fd_step_rad = 1e-7;          // finite-difference step
  bool central_differences = false;   // 14 model updates instead of 7
  // Gradient components refreshed per tick (1..7). 7: the full gradient every tick, as the paper
  // (7 scratch-model updates, the bulk of the tick: 41 us median vs 14 us, bench/control).
  // k < 7: round-robin, each component at most ceil(7/k) - 1 ticks old (the DIM level moves the
  // arm in its null space at < 1 rad/s, i.e. < 7 mrad of staleness at k = 1; measured: the same
  // reconfiguration within 2 %, tests/control). The first DIM tick after a reset or a disabled
  // stretch always computes the full gradient. Default 1: meets the 30 us tick goal.
  int components_per_tick = 1;
};

class DynamicImpactMeasureTask {
public:
  explicit DynamicImpactMeasureTask(const DimTaskConfig& cfg);  // throws ConfigError

  // Gradient of the objective (w_fd or 1/m_u) at q (the scratch model is updated at q + h e_i; its state afterwards is
  // unspecified). w0 = the objective at q (used by forward differences). Returns false if any evaluation
  // was singular (grad is then zero).
  bool gradient(RobotModel& scratch, const Vec7& q, const Eigen::Vector3d& u, double w0, Vec7& grad) const noexcept;
  // Components first, first+1, ... (count of them, cyclic over 0..6) only; the others of grad
  // are left as they are.
  bool gradient_components(RobotModel& scratch, const Vec7& q, const Eigen::Vector3d& u, double w0, int first,
                           int count, Vec7& grad) const noexcept;

  // The DIM level's rows for the HQP level: row 0 = dt grad^T, b(0) = w (eq:min_mi_index),
  // rows 1..7 = sqrt(lambda) I, b = 0 (damping). A must be 8 x 7, b 8.
  void fill_level(const Vec7& grad, double w, double dt, Eigen::Ref<Eigen::MatrixXd> A,
                  Eigen::Ref<Eigen::VectorXd> b) const noexcept;
  static void clear_level(Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::VectorXd> b) noexcept;
  static constexpr int kRows = 8;

  const DimTaskConfig& config() const noexcept { return cfg_; }

private:
  DimTaskConfig cfg_;
};

}  // namespace imacatch::control
