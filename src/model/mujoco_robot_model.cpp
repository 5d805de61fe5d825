#include "imacatch/model/mujoco_robot_model.hpp"

#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <string>

namespace imacatch::model {

namespace {
constexpr int kArmDofs = 7;
}  // namespace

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
  body_jacp_ = jacp_;
  body_jacr_ = jacr_;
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

// The analytic gradient of mu_u (reflected_mass_gradient.hpp) over the model's bodies: every body
// with mass and a nonzero angular Jacobian is on the arm (the ball's free joint is not among the
// first 7 dofs). Checked against central differences in tests/control (ReflectedMass*).
bool MujocoRobotModel::inverse_reflected_mass_gradient(const Eigen::Vector3d& u, Vec7& grad) const noexcept {
  if (!rmm_gradient_.begin(mass_, jacobian_, u, grad)) return false;
  const int nv = m_->nv;
  for (int b = 1; b < m_->nbody; ++b) {
    const double mass = m_->body_mass[b];
    if (!(mass > 0.0)) continue;
    mj_jacBodyCom(m_, d_, body_jacp_.data(), body_jacr_.data(), b);
    Mat37 Jc, Jw;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < kArmDofs; ++c) {
        Jc(r, c) = body_jacp_[static_cast<std::size_t>(r * nv + c)];
        Jw(r, c) = body_jacr_[static_cast<std::size_t>(r * nv + c)];
      }
    if (Jw.isZero(0.0)) continue;  // not on the arm (the ball)
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = d_->ximat[9 * b + 3 * r + c];
    const Eigen::Vector3d diag(m_->body_inertia[3 * b], m_->body_inertia[3 * b + 1], m_->body_inertia[3 * b + 2]);
    rmm_gradient_.add_body(mass, Jc, Jw, R * diag.asDiagonal() * R.transpose(), grad);
  }
  return grad.allFinite();
}

namespace {

Eigen::Isometry3d body_pose(const mjModel* m, int b) {
  const Eigen::Quaterniond q(m->body_quat[4 * b], m->body_quat[4 * b + 1], m->body_quat[4 * b + 2], m->body_quat[4 * b + 3]);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = q.normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(m->body_pos[3 * b], m->body_pos[3 * b + 1], m->body_pos[3 * b + 2]);
  return t;
}

BodyInertia body_inertia(const mjModel* m, int b) {
  const Eigen::Quaterniond q(m->body_iquat[4 * b], m->body_iquat[4 * b + 1], m->body_iquat[4 * b + 2], m->body_iquat[4 * b + 3]);
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  const Eigen::Vector3d d(m->body_inertia[3 * b], m->body_inertia[3 * b + 1], m->body_inertia[3 * b + 2]);
  return {m->body_mass[b], Eigen::Vector3d(m->body_ipos[3 * b], m->body_ipos[3 * b + 1], m->body_ipos[3 * b + 2]),
          R * d.asDiagonal() * R.transpose()};
}

// The DH row of a body offset: RotX(alpha) TransX(a) then TransZ(d) after the joint; the offset
// must be (a, -sin(alpha) d, cos(alpha) d) with a pure rotation about x.
DhRow dh_row(const Eigen::Isometry3d& t, int joint) {
  const Eigen::AngleAxisd aa(t.linear());
  const double alpha = std::abs(aa.angle()) < 1e-12 ? 0.0 : aa.angle() * aa.axis().x();
  const Eigen::Matrix3d Rx = Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()).toRotationMatrix();
  if ((Rx - t.linear()).norm() > 1e-9)
    throw std::runtime_error("panda_parameters_from_mujoco: link" + std::to_string(joint) +
                             ": the body rotation is not a rotation about x");
  // p = a e_x + d Rx e_z.
  const Eigen::Vector3d p = t.translation();
  const double a = p.x();
  const double d = Rx.col(2).dot(p);
  if ((p - a * Eigen::Vector3d::UnitX() - d * Rx.col(2)).norm() > 1e-9)
    throw std::runtime_error("panda_parameters_from_mujoco: link" + std::to_string(joint) +
                             ": the body offset is not a modified-DH offset");
  return {a, d, alpha};
}

}  // namespace

PandaParameters panda_parameters_from_mujoco(const mjModel* m, const std::string& site) {
  const MujocoRobotModel check(m, site);  // validates the joints and the site
  PandaParameters p;
  int link7 = -1;
  for (int i = 0; i < kArmDofs; ++i) {
    const std::string name = "link" + std::to_string(i + 1);
    const int b = mj_name2id(m, mjOBJ_BODY, name.c_str());
    if (b < 0 || m->jnt_bodyid[mj_name2id(m, mjOBJ_JOINT, ("joint" + std::to_string(i + 1)).c_str())] != b)
      throw std::runtime_error("panda_parameters_from_mujoco: joint" + std::to_string(i + 1) + " is not on body " + name);
    p.joints[static_cast<std::size_t>(i)] = dh_row(body_pose(m, b), i + 1);
    p.links[static_cast<std::size_t>(i)] = body_inertia(m, b);
    p.armature_kgm2(i) = m->dof_armature[i];
    link7 = b;
  }
  // Bodies welded below link 7 (no joint of their own): merged into link 7 at their pose.
  for (int b = link7 + 1; b < m->nbody; ++b) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    int a = b;
    while (a > link7 && m->body_jntnum[a] == 0) {
      pose = body_pose(m, a) * pose;
      a = m->body_parentid[a];
    }
    if (a != link7) continue;
    p.links[6] = combine(p.links[6], body_inertia(m, b), pose);
  }
  const int s = mj_name2id(m, mjOBJ_SITE, site.c_str());
  Eigen::Isometry3d sp = Eigen::Isometry3d::Identity();
  const Eigen::Quaterniond sq(m->site_quat[4 * s], m->site_quat[4 * s + 1], m->site_quat[4 * s + 2], m->site_quat[4 * s + 3]);
  sp.linear() = sq.normalized().toRotationMatrix();
  sp.translation() = Eigen::Vector3d(m->site_pos[3 * s], m->site_pos[3 * s + 1], m->site_pos[3 * s + 2]);
  for (int a = m->site_bodyid[s]; a > link7; a = m->body_parentid[a]) sp = body_pose(m, a) * sp;
  p.catch_point_in_link7 = sp;
  p.gravity_mps2 = Eigen::Vector3d(m->opt.gravity[0], m->opt.gravity[1], m->opt.gravity[2]);
  return p;
}

}  // namespace imacatch::model
