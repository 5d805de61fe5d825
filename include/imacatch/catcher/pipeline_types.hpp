#pragma once
// The value types between the catching pipeline and its users: measurements in, the robot's
// input, the configuration and the state the pipeline reports after every tick.
#include "imacatch/catcher/method.hpp"
#include "imacatch/control/hqp_controller.hpp"
#include "imacatch/control/impact_detector.hpp"
#include "imacatch/control/stiffness_policy.hpp"
#include "imacatch/estimation/ballistic_kalman_filter.hpp"
#include "imacatch/estimation/catch_prediction.hpp"
#include "imacatch/planning/catch_height_selector.hpp"
#include "imacatch/planning/poc_planner.hpp"
#include "imacatch/planning/reference_interpolator.hpp"
#include "imacatch/planning/velocity_matching_planner.hpp"

#include <Eigen/Core>

namespace imacatch::catcher {

// A position of the object (ball centre, world frame) and the time it was captured.
struct ObjectMeasurement {
  double t_s = 0.0;
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();
};

// What the robot gives the pipeline every tick.
struct RobotInput {
  double t_s = 0.0;
  control::Vec7 q = control::Vec7::Zero(), dq = control::Vec7::Zero();
  Eigen::Vector3d force_world_N = Eigen::Vector3d::Zero();  // raw F/T reading (not tared), world frame
};

enum class FilterKind { z, zy, xyz };  // 1-D [p_z, pdot_z], the paper's 2-D, full 3-D

struct PipelineConfig {
  MethodSpec method;
  double dt_s = 0.001;
  // Estimation (sec:estimator).
  FilterKind filter = FilterKind::z;
  estimation::KalmanConfig kalman;
  // Initial guess of the filter's state, per world axis (only the filtered axes are used). The
  // paper's: 1-D [p_z, pdot_z] = [0.7, 0], 2-D [0.3, 1, -1.6, 2.5].
  Eigen::Vector3d x0_position{0.45, 0.0, 0.7};
  Eigen::Vector3d x0_velocity{0.0, 0.0, 0.0};
  estimation::CatchConfig catching;  // catching height, ball radius, workspace; unobserved axes
  bool catch_height_auto = false;    // first stage eq:general_QP_formulation_old (CatchHeightSelector)
  planning::CatchHeightConfig catch_height;
  // Planning (sec:vm_planner) and the 1 kHz middle layer.
  planning::PlannerConfig planner;
  planning::InterpolationMode interpolation = planning::InterpolationMode::linear;
  // The basket facing the ball (issue 18, planning::to_facing_catch_target): the planner's
  // orientation axes aim the basket normal against the predicted incoming velocity at t_c, tilted
  // at most max_tilt_rad; POC levels it out again over Delta t_poc. false: held horizontal (paper).
  bool orient_basket = false;
  double max_tilt_rad = 0.7854;
  // FP (sec:experiments): "the planner outputs only a constant position estimated for the
  // catching point (null velocity)": the reference steps to the predicted point (step, the
  // paper). time_optimal: planning::FixedPositionPlanner's limited rest-to-rest move instead.
  enum class FpProfile { step, time_optimal } fp_profile = FpProfile::step;
  // Post-catch (sec:poc): the cubic, impact detection, when POC starts without contact.
  planning::PocPlannerConfig poc;
  control::ImpactDetectorConfig impact;
  double tare_duration_s = 0.05;  // the F/T sensor is tared over the first ticks (robot still)
  // The end of the estimated trajectory, t >= t_c + this margin, without a detected impact:
  // VIC starts POC there; the other methods hold (method.hpp, PreImpact).
  double poc_after_tc_s = 0.0;
  // Stiffness (VIC): the learned profile K_d(Delta d_h) (learning::GmrStiffness behind the seam),
  // required for VIC; the pipeline does not own it.
  control::StiffnessProfile* vic_profile = nullptr;
  control::VariableStiffnessConfig vic;
  // Control (sec:method_hqp, sec:jic).
  control::HqpControllerConfig hqp;
};

enum class PipelinePhase { PRC, POC };

// What the pipeline believes and commands after a tick (for logging and display).
struct PipelineState {
  double t_s = 0.0;
  PipelinePhase phase = PipelinePhase::PRC;
  bool poc_by_force = false;
  double t_poc_start_s = -1.0;
  // PreImpact::hold: from t_c until the detected impact the reference is the previous position
  // with zero velocity (sec:exp1D); t_hold_start_s is when that began (-1: never).
  bool holding = false;
  double t_hold_start_s = -1.0;
  bool impact_detected = false;  // the F/T impact detector fired (at any time)
  int measurements_this_tick = 0;
  int measurements_total = 0;
  bool has_estimate = false;
  Eigen::Vector3d ball_est_m = Eigen::Vector3d::Zero();     // filter state in world coordinates
  bool has_prediction = false;                               // a usable catch prediction so far
  estimation::CatchPrediction prediction;                    // the last usable one
  double catch_height_m = 0.35;
  planning::PlanStatus plan_status = planning::PlanStatus::hold;
  bool replanned = false;  // the planner ran on this tick (plan_status is its status)
  int plans = 0;
  double last_plan_solve_s = 0.0;
  control::CartesianReference reference;
  Eigen::Vector3d force_ext_N = Eigen::Vector3d::Zero();     // impact detector's compensated force
  control::ControllerStatus controller = control::ControllerStatus::ok;
  double w_fd = 0.0;
  double m_u = 0.0;  // eq:rmm_def along the impact direction u (kg), every tick
  control::Vec7 tau = control::Vec7::Zero();
};

}  // namespace imacatch::catcher
