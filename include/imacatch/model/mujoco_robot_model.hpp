#pragma once
// RobotModel on MuJoCo 2.2.2 (the model block's adapter; the only MuJoCo dependency of the
// real-time chain, so the rest builds with IMACATCH_WITH_MUJOCO=OFF): the controller's own mjData made from the plant's (shared,
// read-only) mjModel. It never reads the plant's mjData.
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "imacatch/control/robot_model.hpp"
#include "imacatch/model/panda_parameters.hpp"
#include "imacatch/model/reflected_mass_gradient.hpp"

namespace imacatch::model {

using control::Jacobian;
using control::Mat7;
using control::Vec6;
using control::Vec7;

class MujocoRobotModel final : public control::RobotModel {
public:
  // The model must have hinge joints joint1..joint7 as its first 7 dofs and a site named
  // `site` (the catching point). Throws std::runtime_error naming what is missing.
  explicit MujocoRobotModel(const mjModel* model, const std::string& site = "catch_point");
  ~MujocoRobotModel() override;
  MujocoRobotModel(const MujocoRobotModel&) = delete;
  MujocoRobotModel& operator=(const MujocoRobotModel&) = delete;

  void update(const Vec7& q, const Vec7& dq) noexcept override;

  const Mat7& mass() const noexcept override { return mass_; }
  const Vec7& bias() const noexcept override { return bias_; }
  const Vec7& gravity() const noexcept override { return gravity_; }
  const Vec7& armature() const noexcept override { return armature_; }
  const Jacobian& jacobian() const noexcept override { return jacobian_; }
  const Vec6& jdot_qdot() const noexcept override { return jdot_qdot_; }
  const Eigen::Vector3d& catch_position() const noexcept override { return position_; }
  const Eigen::Matrix3d& catch_rotation() const noexcept override { return rotation_; }
  const Vec6& catch_velocity() const noexcept override { return velocity_; }
  // Analytic, from the bodies' COM Jacobians and inertias (mujoco_robot_model.cpp).
  bool inverse_reflected_mass_gradient(const Eigen::Vector3d& u, Vec7& grad) const noexcept override;

  const mjModel* model() const noexcept { return m_; }
  int site_id() const noexcept { return site_; }

private:
  const mjModel* m_;
  mjData* d_ = nullptr;
  int site_ = -1;
  std::vector<mjtNum> full_m_;  // nv x nv
  std::vector<mjtNum> jacp_, jacr_;  // 3 x nv each
  mutable std::vector<mjtNum> body_jacp_, body_jacr_;  // scratch of the reflected-mass gradient
  mutable InverseReflectedMassGradient rmm_gradient_;
  Mat7 mass_ = Mat7::Zero();
  Vec7 bias_ = Vec7::Zero(), gravity_ = Vec7::Zero(), armature_ = Vec7::Zero();
  Jacobian jacobian_ = Jacobian::Zero();
  Vec6 jdot_qdot_ = Vec6::Zero(), velocity_ = Vec6::Zero();
  Eigen::Vector3d position_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation_ = Eigen::Matrix3d::Identity();
};

// The PandaParameters of a compiled model: the DH rows and link inertials read back from the
// bodies link1..link7 (every body rigidly attached to link 7 merged into it), the armature and
// the catching-point site. Throws std::runtime_error if the model's chain is not the modified-DH
// Panda's (a body offset that no DH row can express).
PandaParameters panda_parameters_from_mujoco(const mjModel* model, const std::string& site = "catch_point");

}  // namespace imacatch::model
