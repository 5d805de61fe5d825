#pragma once
// RobotModel without MuJoCo: the Panda's modified-DH chain and rigid-body inertials
// (PandaParameters), evaluated analytically every update:
//   forward kinematics of the link frames, the COM and catching-point Jacobians (geometric),
//   M(q) = diag(armature) + sum_b m_b J_cb^T J_cb + J_wb^T I_b J_wb           (composite inertia)
//   C(q, dq) dq + g(q) and g(q): recursive Newton-Euler at zero joint acceleration,
//   dJ/dt dq: the catching point's acceleration at zero joint acceleration and zero gravity.
// It is the MuJoCo-free build's robot model and the test double of every pipeline test; on equal
// parameters it agrees with MujocoRobotModel to 1e-9 (tests/model).
#include <array>

#include "imacatch/control/robot_model.hpp"
#include "imacatch/model/panda_parameters.hpp"
#include "imacatch/model/reflected_mass_gradient.hpp"

namespace imacatch::model {

class AnalyticPandaModel final : public control::RobotModel {
public:
  explicit AnalyticPandaModel(const PandaParameters& params = panda_parameters());

  void update(const control::Vec7& q, const control::Vec7& dq) noexcept override;

  const control::Mat7& mass() const noexcept override { return mass_; }
  const control::Vec7& bias() const noexcept override { return bias_; }
  const control::Vec7& gravity() const noexcept override { return gravity_; }
  const control::Vec7& armature() const noexcept override { return params_.armature_kgm2; }
  const control::Jacobian& jacobian() const noexcept override { return jacobian_; }
  const control::Vec6& jdot_qdot() const noexcept override { return jdot_qdot_; }
  const Eigen::Vector3d& catch_position() const noexcept override { return position_; }
  const Eigen::Matrix3d& catch_rotation() const noexcept override { return rotation_; }
  const control::Vec6& catch_velocity() const noexcept override { return velocity_; }
  bool inverse_reflected_mass_gradient(const Eigen::Vector3d& u, control::Vec7& grad) const noexcept override;

  const PandaParameters& parameters() const noexcept { return params_; }

private:
  struct LinkState {
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // link frame in world
    Eigen::Vector3d p = Eigen::Vector3d::Zero();      // link frame origin (on joint axis z)
    Eigen::Vector3d com = Eigen::Vector3d::Zero();    // COM in world
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the COM, world axes
    Eigen::Vector3d w = Eigen::Vector3d::Zero(), dw = Eigen::Vector3d::Zero();  // at qdd = 0
    Eigen::Vector3d a = Eigen::Vector3d::Zero();      // origin acceleration at qdd = 0, no gravity
  };

  void forward_kinematics(const control::Vec7& q) noexcept;
  void velocity_pass(const control::Vec7& dq) noexcept;
  void composite_inertia() noexcept;
  // Newton-Euler backward pass: joint torques from the links' velocities and accelerations
  // (with_motion = false: gravity only).
  void newton_euler(bool with_motion, control::Vec7& tau) const noexcept;
  void catching_point(const control::Vec7& dq) noexcept;
  Mat37 com_jacobian(int link) const noexcept;
  Mat37 angular_jacobian(int link) const noexcept;

  PandaParameters params_;
  std::array<LinkState, 7> links_{};
  control::Mat7 mass_ = control::Mat7::Zero();
  control::Vec7 bias_ = control::Vec7::Zero(), gravity_ = control::Vec7::Zero();
  control::Jacobian jacobian_ = control::Jacobian::Zero();
  control::Vec6 jdot_qdot_ = control::Vec6::Zero(), velocity_ = control::Vec6::Zero();
  Eigen::Vector3d position_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation_ = Eigen::Matrix3d::Identity();
  mutable InverseReflectedMassGradient rmm_gradient_;
};

}  // namespace imacatch::model
