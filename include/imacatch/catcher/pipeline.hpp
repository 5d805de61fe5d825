#pragma once
// The 1 kHz catching pipeline (DESIGN.md data flow, paper fig:framework; the real-time block:
// experiment/ drives it against the testbed): one object that wires
// estimation, the PRC planner, the 1 kHz interpolation, impact detection, the POC planner, the
// stiffness policy, the HQP controller and the joint impedance. It knows nothing of MuJoCo: it
// talks to a robot through RobotModel and RobotInput (measured q, qdot, the raw F/T reading in
// the world frame) and returns joint torques, and it receives object positions from whatever
// perception runs (the event pipeline, or a motion-capture-like direct sensor). The testbed is
// one robot; a libfranka adapter would be another.
//
// One tick reads like mj_forward: the named stages in data-flow order,
//   perceive -> estimate -> plan -> detect_impact -> post_catch -> stiffness -> control.
// Everything is allocated in the constructor; tick() allocates, throws and logs nothing.
#include "imacatch/catcher/pipeline_types.hpp"
#include "imacatch/catcher/pre_catch.hpp"
#include "imacatch/control/joint_impedance.hpp"
#include "imacatch/control/robot_model.hpp"

#include <array>
#include <memory>

namespace imacatch::catcher {

class CatchingPipeline {
public:
  // Throws ConfigError for an invalid configuration (names the field), or VIC without
  // a profile, or a -DIM method without dim_scratch (a second RobotModel on the same robot).
  CatchingPipeline(const PipelineConfig& cfg, control::RobotModel& model, control::RobotModel* dim_scratch = nullptr);

  // Queue an object measurement for the next tick (up to kMaxMeasurementsPerTick; more are
  // dropped and counted). Real-time safe.
  void add_measurement(const ObjectMeasurement& m) noexcept;
  // One 1 kHz tick. Returns the joint torque command (with C qdot + g, eq:joint_imp_ctrl).
  const control::Vec7& tick(const RobotInput& in) noexcept;

  const PipelineState& state() const noexcept { return s_; }
  const PipelineConfig& config() const noexcept { return cfg_; }
  const control::HqpController* controller() const noexcept { return hqp_.get(); }
  const planning::PocPlanner& poc_planner() const noexcept { return poc_; }
  const PreCatch& pre_catch() const noexcept { return pre_; }
  int dropped_measurements() const noexcept { return dropped_; }
  int rejected_measurements() const noexcept;

  static constexpr int kMaxMeasurementsPerTick = 16;

private:
  void stage_perceive() noexcept;
  void stage_estimate() noexcept;
  void stage_plan() noexcept;
  void stage_detect_impact(const RobotInput& in) noexcept;
  void stage_post_catch() noexcept;
  void stage_stiffness() noexcept;
  void stage_control(const RobotInput& in) noexcept;
  void start_poc(bool by_force) noexcept;
  void start_hold() noexcept;
  void orientation_reference(control::CartesianReference& r) const noexcept;
  double level_out_duration(const Eigen::Vector3d& phi) const noexcept;
  bool planner_tick() const noexcept;

  PipelineConfig cfg_;
  control::RobotModel* model_;
  PreCatch pre_;  // estimation, catch prediction, PRC planner, 1 kHz interpolation
  planning::PocPlanner poc_;
  control::ImpactDetector impact_;
  std::unique_ptr<control::StiffnessPolicy> policy_;
  std::unique_ptr<control::HqpController> hqp_;
  control::JointImpedance hold_;
  std::array<ObjectMeasurement, kMaxMeasurementsPerTick> queue_{};
  int queued_ = 0, dropped_ = 0;
  bool started_ = false;
  long tick_index_ = 0;
  int plan_period_ticks_ = 10;
  control::Vec7 q_hold_ = control::Vec7::Zero();
  Eigen::Vector3d x_start_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_start_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d phi_poc_ = Eigen::Vector3d::Zero();  // orientation coordinates at the POC switch
  double level_T_s_ = 0.2;                              // duration of the POC level-out
  control::StiffnessInput stiffness_in_;
  PipelineState s_;
};

}  // namespace imacatch::catcher
