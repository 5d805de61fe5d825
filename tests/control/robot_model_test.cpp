// The test arm's RobotModel (MuJoCo's, or the analytic Panda in a build without MuJoCo) and
// JointImpedance against independent truths: the modified-DH table, finite
// differences, energy identities (tests/control/panda_dh.hpp holds the reference numbers).
#include <random>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "imacatch/control/joint_impedance.hpp"
#include "panda_dh.hpp"
#include "test_robot_model.hpp"

namespace {

using imacatch::control::Jacobian;
using imacatch::control::Mat7;
using imacatch::control::RobotModel;
using imacatch::control::Vec6;
using imacatch::control::Vec7;

const Vec7 kQmin = (Vec7() << -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973).finished();
const Vec7 kQmax = (Vec7() << 2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973).finished();

class RobotModelTest : public ::testing::Test {
protected:
  void SetUp() override { model_ = arm_.make(); }
  Vec7 random_q() {
    Vec7 q;
    for (int i = 0; i < 7; ++i) q(i) = std::uniform_real_distribution<double>(kQmin(i) + 0.1, kQmax(i) - 0.1)(rng_);
    return q;
  }
  Vec7 random_dq() {
    Vec7 v;
    for (int i = 0; i < 7; ++i) v(i) = std::uniform_real_distribution<double>(-2.0, 2.0)(rng_);
    return v;
  }
  imacatch::test::TestArm arm_;
  std::unique_ptr<RobotModel> model_;
  std::mt19937 rng_{42};
};

Eigen::Vector3d rot_log(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

TEST_F(RobotModelTest, ForwardKinematicsMatchesModifiedDH) {
  for (int trial = 0; trial < 50; ++trial) {
    const Vec7 q = random_q();
    const auto f = imacatch::test::dh_frames(q);
    // Catching point: the known fixed offset along the flange z axis; basket rotated 45 deg.
    model_->update(q, Vec7::Zero());
    const Eigen::Vector3d pc = f[8] * Eigen::Vector3d(0, 0, imacatch::test::kCatchOffset);
    EXPECT_LT((model_->catch_position() - pc).norm(), 1e-9);
    const Eigen::Matrix3d rc = f[8].linear() * Eigen::AngleAxisd(imacatch::test::kPiT / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    EXPECT_LT((model_->catch_rotation() - rc).norm(), 1e-9);
  }
}

TEST_F(RobotModelTest, JacobianMatchesFiniteDifferencesOfFK) {
  const double h = 1e-6;
  for (int trial = 0; trial < 20; ++trial) {
    const Vec7 q = random_q();
    model_->update(q, Vec7::Zero());
    const Jacobian j = model_->jacobian();
    const Eigen::Matrix3d r0 = imacatch::test::dh_frames(q)[8].linear();
    (void)r0;
    for (int c = 0; c < 7; ++c) {
      Vec7 qp = q, qm = q;
      qp(c) += h;
      qm(c) -= h;
      const auto fp = imacatch::test::dh_frames(qp)[8] * Eigen::Translation3d(0, 0, imacatch::test::kCatchOffset);
      const auto fm = imacatch::test::dh_frames(qm)[8] * Eigen::Translation3d(0, 0, imacatch::test::kCatchOffset);
      const Eigen::Vector3d dp = (fp.translation() - fm.translation()) / (2 * h);
      const Eigen::Vector3d dw = rot_log(fp.linear() * fm.linear().transpose()) / (2 * h);
      EXPECT_LT((j.col(c).head<3>() - dp).norm(), 1e-7) << "col " << c;
      EXPECT_LT((j.col(c).tail<3>() - dw).norm(), 1e-7) << "col " << c;
    }
    const Vec7 dq = random_dq();
    model_->update(q, dq);
    EXPECT_LT((model_->catch_velocity() - j * dq).norm(), 1e-12);
  }
}

TEST_F(RobotModelTest, MassMatrixSymmetricPositiveDefiniteWithArmature) {
  for (int trial = 0; trial < 20; ++trial) {
    model_->update(random_q(), Vec7::Zero());
    const Mat7& m = model_->mass();
    EXPECT_LT((m - m.transpose()).norm(), 1e-12);
    const Eigen::SelfAdjointEigenSolver<Mat7> es(m);
    EXPECT_GT(es.eigenvalues().minCoeff(), 0.1 - 1e-9);  // armature 0.1 on every joint
    EXPECT_EQ(model_->armature(), Vec7::Constant(0.1));
  }
}

TEST_F(RobotModelTest, GravityMatchesPotentialEnergyGradient) {
  // g(q) = dV/dq with V from the DH chain and the PANDA.md masses/COMs + the end effector.
  const double h = 1e-6;
  for (int trial = 0; trial < 20; ++trial) {
    const Vec7 q = random_q();
    model_->update(q, random_dq());
    for (int i = 0; i < 7; ++i) {
      Vec7 qp = q, qm = q;
      qp(i) += h;
      qm(i) -= h;
      const double gi = (imacatch::test::potential_energy(qp) - imacatch::test::potential_energy(qm)) / (2 * h);
      EXPECT_NEAR(model_->gravity()(i), gi, 1e-6) << "joint " << i + 1;
    }
  }
}

TEST_F(RobotModelTest, CoriolisSatisfiesEnergyIdentity) {
  // dq^T (C dq) = 1/2 dq^T dM/dt dq (skew symmetry of dM/dt - 2C), dM/dt by central differences.
  const double h = 1e-6;
  for (int trial = 0; trial < 20; ++trial) {
    const Vec7 q = random_q(), dq = random_dq();
    model_->update(q + h * dq, Vec7::Zero());
    const Mat7 mp = model_->mass();
    model_->update(q - h * dq, Vec7::Zero());
    const Mat7 mm = model_->mass();
    model_->update(q, dq);
    const Vec7 cdq = model_->bias() - model_->gravity();
    const double lhs = dq.dot(cdq);
    const double rhs = 0.5 * dq.dot(((mp - mm) / (2 * h)) * dq);
    EXPECT_NEAR(lhs, rhs, 1e-6 * (1.0 + std::abs(rhs)));
  }
}

TEST_F(RobotModelTest, JdotQdotMatchesFiniteDifferenceAlongQdot) {
  const double h = 1e-6;
  for (int trial = 0; trial < 20; ++trial) {
    const Vec7 q = random_q(), dq = random_dq();
    model_->update(q + h * dq, Vec7::Zero());
    const Jacobian jp = model_->jacobian();
    model_->update(q - h * dq, Vec7::Zero());
    const Jacobian jm = model_->jacobian();
    model_->update(q, dq);
    const Vec6 ref = ((jp - jm) / (2 * h)) * dq;
    EXPECT_LT((model_->jdot_qdot() - ref).norm(), 1e-6 * (1.0 + ref.norm())) << model_->jdot_qdot().transpose() << " vs " << ref.transpose();
  }
}

TEST_F(RobotModelTest, UpdateAllocatesNothing) {
  const Vec7 q = random_q(), dq = random_dq();
  model_->update(q, dq);
  imacatch::test::AllocationScope scope;
  for (int k = 0; k < 1000; ++k) model_->update(q, dq);
  EXPECT_EQ(scope.count(), 0u);
}

TEST_F(RobotModelTest, JointImpedanceIsEquationJointImpCtrl) {
  imacatch::control::JointImpedanceConfig cfg;
  imacatch::control::JointImpedance ji(cfg);
  const Vec7 q = random_q(), dq = random_dq(), qs = random_q(), dqs = random_dq();
  model_->update(q, dq);
  const Vec7 tau = ji.compute(*model_, q, dq, qs, dqs);
  for (int i = 0; i < 7; ++i) {
    const double kd = 2.0 * std::sqrt(cfg.stiffness_Nm_per_rad(i) * model_->mass()(i, i));
    const double ref = kd * (dqs(i) - dq(i)) + cfg.stiffness_Nm_per_rad(i) * (qs(i) - q(i)) + model_->bias()(i);
    EXPECT_NEAR(tau(i), ref, 1e-9);
  }
  cfg.damping_ratio = 0.0;
  cfg.damping_Nms_per_rad = Vec7::Constant(7.0);
  imacatch::control::JointImpedance fixed(cfg);
  const Vec7 t2 = fixed.compute(*model_, q, dq, q, Vec7::Zero());
  EXPECT_LT((t2 - (-7.0 * dq + model_->bias())).norm(), 1e-9);
  imacatch::test::AllocationScope scope;
  for (int k = 0; k < 100; ++k) ji.compute(*model_, q, dq, qs, dqs);
  EXPECT_EQ(scope.count(), 0u);
  cfg.stiffness_Nm_per_rad(3) = -1.0;
  EXPECT_THROW(imacatch::control::JointImpedance bad(cfg), std::invalid_argument);
}

}  // namespace
