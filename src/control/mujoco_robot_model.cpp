#include "imacatch/control/mujoco_robot_model.hpp"

#include <stdexcept>
#include <string>

namespace imacatch::control {

namespace {
constexpr int kArmDofs = 7;
}

MujocoRobotModel::MujocoRobotModel(const mjModel* model, const std::string& site) : m_(model) {
  if (m_ == nullptr) throw std::runtime_error("MujocoRobotModel: null mjModel");
  if (m_->nv < kArmDofs)
    throw std::runtime_error("MujocoRobotModel: model has " + std::to_string(m_->nv) +
                             " dofs, the Panda needs 7");
  for (int i = 0; i < kArmDofs; ++i) {
    const std::string name = "joint" + std::to_string(i + 1);
    const int j = mj_name2id(m_, mjOBJ_JOINT, name.c_str());
    if (j < 0) throw std::runtime_error("MujocoRobotModel: model has no joint named '" + name + "'");
    if (m_->jnt_type[j] != mjJNT_HINGE || m_->jnt_dofadr[j] != i || m_->jnt_qposadr[j] != i)
      throw std::runtime_error("MujocoRobotModel: joint '" + name +
                               "' must be a hinge with qpos/dof address " + std::to_string(i));
  }
  site_ = mj_name2id(m_, mjOBJ_SITE, site.c_str());
  if (site_ < 0) throw std::runtime_error("MujocoRobotModel: model has no site named '" + site + "'");

  d_ = mj_makeData(m_);
  if (d_ == nullptr) throw std::runtime_error("MujocoRobotModel: mj_makeData failed");
  // Non-arm dofs (the ball) stay at qpos0 with zero velocity; they are decoupled from the arm in
  // M and never enter the 7x7 blocks read below. No collision detection is run on this mjData.
  full_m_.assign(static_cast<std::size_t>(m_->nv) * static_cast<std::size_t>(m_->nv), 0.0);
  jacp_.assign(3 * static_cast<std::size_t>(m_->nv), 0.0);
  jacr_.assign(3 * static_cast<std::size_t>(m_->nv), 0.0);
  for (int i = 0; i < kArmDofs; ++i) armature_(i) = m_->dof_armature[i];
  update(Vec7::Zero(), Vec7::Zero());
}

MujocoRobotModel::~MujocoRobotModel() {
  if (d_ != nullptr) mj_deleteData(d_);
}

void MujocoRobotModel::update(const Vec7& q, const Vec7& dq) noexcept {
  const int nv = m_->nv;
  for (int i = 0; i < kArmDofs; ++i) {
    d_->qpos[i] = q(i);
    d_->qvel[i] = 0.0;
  }
  // Position stage: kinematics, com-based quantities, composite rigid body inertia (with armature).
  mj_kinematics(m_, d_);
  mj_comPos(m_, d_);
  mj_crb(m_, d_);
  mj_fullM(m_, full_m_.data(), d_->qM);
  for (int r = 0; r < kArmDofs; ++r)
    for (int c = 0; c < kArmDofs; ++c) mass_(r, c) = full_m_[static_cast<std::size_t>(r * nv + c)];

  // g(q): RNE at zero velocity and zero acceleration.
  mj_comVel(m_, d_);
  mj_rne(m_, d_, 0, d_->qfrc_bias);
  for (int i = 0; i < kArmDofs; ++i) gravity_(i) = d_->qfrc_bias[i];

  // C dq + g: RNE at the actual velocity, zero acceleration.
  for (int i = 0; i < kArmDofs; ++i) d_->qvel[i] = dq(i);
  mj_comVel(m_, d_);
  mj_rne(m_, d_, 0, d_->qfrc_bias);
  for (int i = 0; i < kArmDofs; ++i) bias_(i) = d_->qfrc_bias[i];

  // Catching point pose and Jacobian (MuJoCo: row-major 3 x nv blocks).
  mj_jacSite(m_, d_, jacp_.data(), jacr_.data(), site_);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < kArmDofs; ++c) {
      jacobian_(r, c) = jacp_[static_cast<std::size_t>(r * nv + c)];
      jacobian_(r + 3, c) = jacr_[static_cast<std::size_t>(r * nv + c)];
    }
  for (int k = 0; k < 3; ++k) position_(k) = d_->site_xpos[3 * site_ + k];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rotation_(r, c) = d_->site_xmat[9 * site_ + 3 * r + c];
  velocity_.noalias() = jacobian_ * dq;

  // dJ/dt dq: acceleration of the site at qacc = 0 (mj_jacDot does not exist in 2.2.2).
  // mj_rnePostConstraint propagates cacc from qacc; the world's cacc is -gravity, so the
  // result carries an accelerometer-like +g that is removed here. mj_objectAcceleration adds the
  // omega x v term, giving the classical (not spatial) acceleration of the point.
  for (int i = 0; i < nv; ++i) d_->qacc[i] = 0.0;
  mj_rnePostConstraint(m_, d_);
  mjtNum acc[6];
  mj_objectAcceleration(m_, d_, mjOBJ_SITE, site_, acc, 0);
  for (int k = 0; k < 3; ++k) {
    jdot_qdot_(k) = acc[3 + k] + m_->opt.gravity[k];
    jdot_qdot_(3 + k) = acc[k];
  }
}

}  // namespace imacatch::control
