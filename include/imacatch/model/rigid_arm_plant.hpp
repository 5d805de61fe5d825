#pragma once
// A MuJoCo-free stand-in for the arm itself: the rigid Panda of AnalyticPandaModel integrated in
// time, M(q) qdd = tau - C(q, dq) dq - g(q) - D dq + J^T F_ext, semi-implicit Euler over substeps,
// commanded torques clamped to the motors' ranges (as the testbed's ctrllimited motors). It lets
// the real-time pipeline run closed loop in tests and in a build without the simulator. It models
// no contact, no safety reflex and no sensor: those are the testbed's (sim/).
#include "imacatch/model/analytic_panda_model.hpp"

namespace imacatch::model {

struct RigidArmPlantConfig {
  double physics_dt_s = 0.00025;                         // 4 substeps per 1 kHz tick (the testbed's step)
  control::Vec7 damping_Nms = control::Vec7::Constant(1.0);  // viscous joint damping (models/panda_basket.xml)
  control::Vec7 torque_limit_Nm = (control::Vec7() << 87, 87, 87, 87, 12, 12, 12).finished();  // PANDA.md
};

class RigidArmPlant {
public:
  RigidArmPlant(const PandaParameters& params, const RigidArmPlantConfig& cfg, const control::Vec7& q0);

  // Advance by `duration_s` (a whole number of physics steps, at least one) under the commanded
  // torque (clamped) and an external force at the catching point (world frame, N).
  // Real-time: no allocation, no throw.
  void step(const control::Vec7& tau_cmd, double duration_s,
            const Eigen::Vector3d& force_at_catch_point_N = Eigen::Vector3d::Zero()) noexcept;

  const control::Vec7& q() const noexcept { return q_; }
  const control::Vec7& dq() const noexcept { return dq_; }
  double time_s() const noexcept { return t_; }
  const control::Vec7& applied_torque() const noexcept { return tau_; }  // after clamping
  const AnalyticPandaModel& model() const noexcept { return model_; }  // at the current state

private:
  RigidArmPlantConfig cfg_;
  AnalyticPandaModel model_;
  control::Vec7 q_, dq_ = control::Vec7::Zero(), tau_ = control::Vec7::Zero();
  double t_ = 0.0;
};

}  // namespace imacatch::model
