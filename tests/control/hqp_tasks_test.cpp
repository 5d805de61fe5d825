// The controller's parts against independent truths: rotation logs against Eigen's AngleAxis,
// the joint-limit box against eq:qp_constraints, the DIM index against its definition with an
// explicitly formed pseudo-inverse, its gradient against central finite differences, the DIM
// row against eq:min_mi_index, the stiffness policies against their definitions.
#include <cmath>
#include <random>
#include <stdexcept>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "imacatch/control/clik_task.hpp"
#include "imacatch/control/dim_task.hpp"
#include "imacatch/error.hpp"
#include "imacatch/control/hqp_controller.hpp"
#include "imacatch/control/joint_limits.hpp"
#include "imacatch/control/orientation.hpp"
#include "imacatch/control/stiffness_policy.hpp"
#include "test_robot_model.hpp"

namespace {

using namespace imacatch::control;

const Vec7 kQ0 = (Vec7() << 1.609690, -0.948165, -1.669117, -2.462592, 1.930682, 1.042681, 0.0).finished();

TEST(Orientation, RotationLogMatchesAngleAxis) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d axis = Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized();
    const double angle = 3.14159 * std::abs(U(rng));
    const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    EXPECT_LT((rotation_log(R) - angle * axis).norm(), 1e-9) << angle;
  }
  EXPECT_LT(rotation_log(Eigen::Matrix3d::Identity()).norm(), 1e-15);
  const Eigen::Matrix3d tiny = Eigen::AngleAxisd(1e-10, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(rotation_log(tiny).z(), 1e-10, 1e-18);
}

TEST(Orientation, ErrorIsContinuousThroughPi) {
  // R_d turns about z from 0 to 1.5 pi away from R_a in 1 mrad steps: the shortest-rotation
  // vector would jump from +pi z to -pi z; the tracked error grows smoothly past pi.
  OrientationError e;
  const Eigen::Matrix3d Ra = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  double prev = 0.0, max_step = 0.0;
  for (int k = 0; k <= 4712; ++k) {
    const double a = 1e-3 * k;
    const Eigen::Matrix3d Rd = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix() * Ra;
    const Eigen::Vector3d v = e.update(Rd, Ra);
    EXPECT_NEAR(v.z(), a, 1e-9);
    EXPECT_LT(v.head<2>().norm(), 1e-9);
    if (k > 0) max_step = std::max(max_step, std::abs(v.z() - prev));
    prev = v.z();
  }
  EXPECT_LT(max_step, 1.1e-3);
  // The stateless log takes the short way: -pi/2 at 1.5 pi.
  const Eigen::Matrix3d R15 = Eigen::AngleAxisd(1.5 * M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(rotation_log(R15).z(), -0.5 * M_PI, 1e-9);
}

TEST(JointLimits, BoxRespectsAllThreeRowsInside) {
  const JointLimits lim{JointLimitsConfig{}};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  Vec7 lb, ub;
  const double dt = 1e-3;
  for (int k = 0; k < 2000; ++k) {
    Vec7 q, dq;
    for (int i = 0; i < 7; ++i) {
      q(i) = lim.q_lo()(i) + U(rng) * (lim.q_hi()(i) - lim.q_lo()(i));
      dq(i) = (2 * U(rng) - 1) * lim.dq_lim()(i);
    }
    lim.compute(q, dq, dt, lb, ub);
    for (int i = 0; i < 7; ++i) {
      ASSERT_LE(lb(i), ub(i));
      if (ub(i) > lb(i)) {  // plain intersection (not a recovery collapse)
        EXPECT_GE(lb(i), -lim.dq_lim()(i) - 1e-12);
        EXPECT_LE(ub(i), lim.dq_lim()(i) + 1e-12);
        EXPECT_GE(lb(i), dq(i) - lim.ddq_lim()(i) * dt - 1e-12);
        EXPECT_LE(ub(i), dq(i) + lim.ddq_lim()(i) * dt + 1e-12);
        EXPECT_LE(q(i) + ub(i) * dt, lim.q_hi()(i) + 1e-12);
        EXPECT_GE(q(i) + lb(i) * dt, lim.q_lo()(i) - 1e-12);
      }
    }
  }
}

TEST(JointLimits, BrakesBeforeTheLimitAndReturnsFromOutside) {
  const JointLimits lim{JointLimitsConfig{}};
  const double dt = 1e-3;
  // Joint 1 runs at full speed towards q_max: following the upper bound every tick, it stops
  // before the (margin-shrunk) limit and never crosses it.
  Vec7 q = kQ0, dq = Vec7::Zero(), lb, ub;
  dq(0) = lim.dq_lim()(0);
  double qmax_reached = q(0);
  for (int k = 0; k < 5000; ++k) {
    lim.compute(q, dq, dt, lb, ub);
    dq(0) = ub(0);
    for (int i = 1; i < 7; ++i) dq(i) = std::clamp(0.0, lb(i), ub(i));
    q += dq * dt;
    qmax_reached = std::max(qmax_reached, q(0));
  }
  EXPECT_LE(qmax_reached, lim.q_hi()(0) + 1e-4);
  EXPECT_GT(qmax_reached, lim.q_hi()(0) - 1e-2);
  // Start 0.2 rad beyond q_max on joint 2 and 2 rad/s beyond... (moving outwards at q̇_max):
  // the box is never empty and the joint comes back continuously.
  q = kQ0;
  q(1) = lim.config().q_max(1) + 0.2;
  dq.setZero();
  dq(1) = lim.dq_lim()(1);
  double max_jump = 0;
  bool plain_seen = false;
  for (int k = 0; k < 5000; ++k) {
    const bool plain = lim.compute(q, dq, dt, lb, ub);
    for (int i = 0; i < 7; ++i) ASSERT_LE(lb(i), ub(i));
    const double next = std::clamp(0.0, lb(1), ub(1));
    max_jump = std::max(max_jump, std::abs(next - dq(1)));
    dq(1) = next;
    q += dq * dt;
    if (k > 10 && plain) plain_seen = true;
  }
  EXPECT_LE(max_jump, lim.ddq_lim()(1) * dt + 1e-12);  // continuous: acceleration-limited
  EXPECT_LE(q(1), lim.q_hi()(1) + 1e-9);
  EXPECT_TRUE(plain_seen);
}

TEST(JointLimits, RejectsBadConfiguration) {
  JointLimitsConfig c;
  c.velocity_scale = 0.0;
  EXPECT_THROW(JointLimits{c}, std::invalid_argument);
  c = JointLimitsConfig{};
  c.position_margin_rad = 2.0;
  EXPECT_THROW(JointLimits{c}, std::invalid_argument);
  c = JointLimitsConfig{};
  c.ddq_max(3) = -1;
  EXPECT_THROW(JointLimits{c}, std::invalid_argument);
}

class DimTest : public ::testing::Test {
protected:
  void SetUp() override {
    model_ = arm_.make();
    scratch_ = arm_.make();
  }
  double w_at(const Vec7& q, const Eigen::Vector3d& u) {
    scratch_->update(q, Vec7::Zero());
    return evaluate_dim(*scratch_, u).w_fd;
  }
  // A random pose near q0 and a random impact direction around -z; model_ updated at the pose.
  Eigen::Vector3d random_pose_and_direction(std::mt19937& rng) {
    std::normal_distribution<double> N(0, 0.3);
    Vec7 q = kQ0;
    for (int i = 0; i < 7; ++i) q(i) += N(rng);
    const Eigen::Vector3d u = Eigen::Vector3d(N(rng), N(rng), N(rng) - 1.0);
    model_->update(q, Vec7::Zero());
    return u;
  }
  imacatch::test::TestArm arm_;
  std::unique_ptr<RobotModel> model_, scratch_;
};

TEST_F(DimTest, IndexMatchesItsDefinitionWithTheDynamicallyConsistentInverse) {
  std::mt19937 rng(7);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector3d u = random_pose_and_direction(rng);
    const Eigen::MatrixXd M = model_->mass(), J = model_->jacobian();
    const Eigen::MatrixXd Minv = M.inverse();
    const Eigen::MatrixXd Lambda = (J * Minv * J.transpose()).inverse();
    const Eigen::MatrixXd Jplus = Minv * J.transpose() * Lambda;  // dynamically consistent J^+
    Eigen::VectorXd u6 = Eigen::VectorXd::Zero(6);
    u6.head<3>() = u.normalized();
    const double w_def = (u6.transpose() * Jplus.transpose() * M * M.transpose() * Jplus * u6)(0);  // eq:dm_index
    const Eigen::Matrix3d Lv_inv = (J.topRows(3) * Minv * J.topRows(3).transpose());
    const double m_def = 1.0 / (u.normalized().dot(Lv_inv * u.normalized()));  // eq:rmm_def
    const DimValue v = evaluate_dim(*model_, u);
    ASSERT_TRUE(v.ok);
    EXPECT_NEAR(v.w_fd, w_def, 1e-10 * w_def);
    EXPECT_NEAR(v.m_u, m_def, 1e-10 * m_def);
    EXPECT_NEAR((J * Jplus - Eigen::MatrixXd::Identity(6, 6)).norm(), 0.0, 1e-9);
  }
  EXPECT_FALSE(evaluate_dim(*model_, Eigen::Vector3d::Zero()).ok);
}

// The three readings of eq:dm_index's J^+ (DimInverse): each w_fd is |M qdot|^2 for the solution
// of J qdot = u that minimises qdot^T W qdot (W = M, M^2, I). Independent truth: qdot = qdot_p +
// N z over the SVD null space N of J, z from the weighted normal equations; then the momentum
// reading is the smallest |M qdot|^2 of all solutions, so it is below the other two.
TEST_F(DimTest, EachPseudoInverseReadingIsItsWeightedMinimumNormSolution) {
  std::mt19937 rng(19);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector3d u = random_pose_and_direction(rng);
    const Eigen::MatrixXd M = model_->mass(), J = model_->jacobian();
    Eigen::VectorXd u6 = Eigen::VectorXd::Zero(6);
    u6.head<3>() = u.normalized();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::VectorXd qp = svd.solve(u6);
    const Eigen::MatrixXd Nn = svd.matrixV().rightCols(1);  // J is 6 x 7 of rank 6
    const auto momentum_of = [&](const Eigen::MatrixXd& W) {
      const Eigen::VectorXd z = -(Nn.transpose() * W * Nn).ldlt().solve(Nn.transpose() * W * qp);
      const Eigen::VectorXd dq = qp + Nn * z;
      EXPECT_NEAR((J * dq - u6).norm(), 0.0, 1e-9);
      return (M * dq).squaredNorm();
    };
    const double w_dyn = momentum_of(M), w_mom = momentum_of(M * M),
                 w_kin = momentum_of(Eigen::MatrixXd::Identity(7, 7));
    const DimValue vd = evaluate_dim(*model_, u, DimInverse::dynamic);
    const DimValue vm = evaluate_dim(*model_, u, DimInverse::momentum);
    const DimValue vk = evaluate_dim(*model_, u, DimInverse::kinematic);
    ASSERT_TRUE(vd.ok && vm.ok && vk.ok);
    EXPECT_NEAR(vd.w_fd, w_dyn, 1e-8 * w_dyn);
    EXPECT_NEAR(vm.w_fd, w_mom, 1e-8 * w_mom);
    EXPECT_NEAR(vk.w_fd, w_kin, 1e-8 * w_kin);
    EXPECT_LE(vm.w_fd, vd.w_fd * (1 + 1e-12));
    EXPECT_LE(vm.w_fd, vk.w_fd * (1 + 1e-12));
    // m_u does not depend on the reading.
    EXPECT_EQ(vd.m_u, vm.m_u);
    EXPECT_EQ(vd.m_u, vk.m_u);
    // The momentum reading is the inverse of eq:dyn_impact_ellipsoid's form along u.
    const Eigen::MatrixXd Minv = M.inverse();
    EXPECT_NEAR(vm.w_fd, u6.dot((J * Minv * Minv * J.transpose()).ldlt().solve(u6)), 1e-8 * w_mom);
  }
}

// The level ascends the index of its own reading: its finite-difference gradient is built from
// the configured DimInverse (forward differences against central ones of that reading).
TEST_F(DimTest, GradientFollowsTheConfiguredReading) {
  for (DimInverse inv : {DimInverse::momentum, DimInverse::kinematic}) {
    DimTaskConfig c;
    c.inverse = inv;
    const DynamicImpactMeasureTask task(c);
    const Vec7 q = kQ0;
    const Eigen::Vector3d u(0.1, -0.2, -1.0);
    model_->update(q, Vec7::Zero());
    const double w0 = evaluate_dim(*model_, u, inv).w_fd;
    Vec7 g;
    ASSERT_TRUE(task.gradient(*scratch_, q, u, w0, g));
    Vec7 gc, gd;
    for (int i = 0; i < 7; ++i) {
      Vec7 qp = q, qm = q;
      qp(i) += 1e-5;
      qm(i) -= 1e-5;
      scratch_->update(qp, Vec7::Zero());
      const double wp = evaluate_dim(*scratch_, u, inv).w_fd, dp = evaluate_dim(*scratch_, u).w_fd;
      scratch_->update(qm, Vec7::Zero());
      gc(i) = (wp - evaluate_dim(*scratch_, u, inv).w_fd) / 2e-5;
      gd(i) = (dp - evaluate_dim(*scratch_, u).w_fd) / 2e-5;
    }
    EXPECT_LT((g - gc).norm(), 1e-5 * gc.norm()) << to_string(inv);
    EXPECT_GT((g - gd).norm(), 1e-3 * gd.norm()) << to_string(inv);  // not the dynamic reading's
  }
}

TEST_F(DimTest, GradientMatchesCentralFiniteDifferences) {
  std::mt19937 rng(11);
  std::normal_distribution<double> N(0, 0.3);
  for (bool central : {false, true}) {
    DimTaskConfig c;
    c.central_differences = central;
    const DynamicImpactMeasureTask task(c);
    double worst = 0;
    for (int k = 0; k < 10; ++k) {
      Vec7 q = kQ0;
      for (int i = 0; i < 7; ++i) q(i) += N(rng);
      const Eigen::Vector3d u(0.2 * N(rng), 0.2 * N(rng), -1.0);
      model_->update(q, Vec7::Zero());
      const double w0 = evaluate_dim(*model_, u).w_fd;
      Vec7 g;
      ASSERT_TRUE(task.gradient(*scratch_, q, u, w0, g));
      // Independent truth: central differences with a larger step (h = 1e-5, truncation ~1e-10).
      Vec7 gc;
      for (int i = 0; i < 7; ++i) {
        Vec7 qp = q, qm = q;
        qp(i) += 1e-5;
        qm(i) -= 1e-5;
        gc(i) = (w_at(qp, u) - w_at(qm, u)) / 2e-5;
      }
      worst = std::max(worst, (g - gc).norm() / gc.norm());
      // The model the other tasks use was not touched.
      const Eigen::Vector3d p0 = model_->catch_position();
      model_->update(q, Vec7::Zero());
      EXPECT_EQ((model_->catch_position() - p0).norm(), 0.0);
    }
    std::printf("[dim] gradient (%s differences) vs central FD: worst relative error %.2e\n",
                central ? "central" : "forward", worst);
    EXPECT_LT(worst, 1e-5);
  }
}

TEST_F(DimTest, RowIsTheHessianFreeObjective) {
  // 1/2 |a qdot - b|^2 - b^2/2 == eq:min_mi_index for every qdot; the damping rows add
  // lambda/2 |qdot|^2 with lambda = dt w^2 / gain.
  DimTaskConfig c;
  const DynamicImpactMeasureTask task(c);
  std::mt19937 rng(2);
  std::normal_distribution<double> N(0, 1);
  Vec7 grad;
  for (int i = 0; i < 7; ++i) grad(i) = N(rng);
  const double w = 4.4, dt = 1e-3;
  Eigen::MatrixXd A(DynamicImpactMeasureTask::kRows, 7);
  Eigen::VectorXd b(DynamicImpactMeasureTask::kRows);
  task.fill_level(grad, w, dt, A, b);
  const double lambda = dt * w * w / c.gain;
  for (int k = 0; k < 20; ++k) {
    Vec7 qd;
    for (int i = 0; i < 7; ++i) qd(i) = N(rng);
    const double ls = 0.5 * (A * qd - b).squaredNorm() - 0.5 * w * w;
    const double paper = 0.5 * dt * dt * qd.dot(grad * grad.transpose() * qd) - w * dt * grad.dot(qd);
    EXPECT_NEAR(ls, paper + 0.5 * lambda * qd.squaredNorm(), 1e-12 * (1 + std::abs(ls)));
  }
  // Sign: the unconstrained optimum of the row increases w (grad . qdot > 0): it maximises w_fd.
  const Vec7 qd_star = A.topRows(1).completeOrthogonalDecomposition().solve(b.head(1));
  EXPECT_GT(grad.dot(qd_star), 0.0);
}

TEST(StiffnessPolicy, ConstantsSwitchedAndVariable) {
  EXPECT_DOUBLE_EQ(kKH, 45.0);
  EXPECT_DOUBLE_EQ(kKL, 9.0);
  ConstantStiffness lo = ConstantStiffness::low(), hi = ConstantStiffness::high();
  StiffnessInput in;
  EXPECT_TRUE((lo.gains(in).K_p.array() == kKL).all());
  EXPECT_TRUE((hi.gains(in).K_p.array() == kKH).all());
  SwitchedStiffness sic = SwitchedStiffness::high_to_low();
  EXPECT_TRUE((sic.gains(in).K_p.array() == kKH).all());
  // POC without a detected impact (VIC's end of the estimated trajectory): SIC stays at K_H.
  in.phase = CatchPhase::post_catch;
  EXPECT_TRUE((sic.gains(in).K_p.array() == kKH).all());
  in.impact_detected = true;
  EXPECT_TRUE((sic.gains(in).K_p.array() == kKL).all());

  // VIC with a synthetic profile: K_d = 150 N/m at the catch rising linearly to 1500 N/m
  // (above K_d^max: clamped to K_p^max) with the POC progress.
  FunctionStiffnessProfile profile([](const StiffnessInput& s) { return Vec6(Vec6::Constant(150.0 + 1350.0 * s.poc_progress)); });
  VariableStiffnessPolicy vic(VariableStiffnessConfig{}, profile);
  StiffnessInput pre;
  EXPECT_TRUE((vic.gains(pre).K_p.array() == kKH).all());
  // At the catch (progress 0) the target is 45 * 150 / 750 = 9; the filter starts from 45.
  StiffnessInput post;
  post.phase = CatchPhase::post_catch;  // VIC runs from the start of POC, impact or not
  double kp = kKH;
  for (int k = 0; k < 100; ++k) {
    kp = 0.05 * 9.0 + 0.95 * kp;
    EXPECT_NEAR(vic.gains(post).K_p(2), kp, 1e-12);
  }
  EXPECT_NEAR(kp, 9.0 + 36.0 * std::pow(0.95, 100), 1e-9);
  post.poc_progress = 1.0;  // 1500 N/m > K_d^max: K_p -> K_p^max
  for (int k = 0; k < 1000; ++k) vic.gains(post);
  EXPECT_NEAR(vic.gains(post).K_p(0), kKpMax, 1e-9);
  vic.reset();
  EXPECT_TRUE((vic.gains(pre).K_p.array() == kKH).all());
  StiffnessGains bad;
  bad.K_p(1) = -1;
  EXPECT_THROW(ConstantStiffness{bad}, std::invalid_argument);
  EXPECT_THROW(FunctionStiffnessProfile{nullptr}, std::invalid_argument);
}

TEST(StiffnessPolicy, MethodSuffixSelectsDim) {
  EXPECT_TRUE(method_uses_dim("VM-VIC-DIM"));
  EXPECT_TRUE(method_uses_dim("FP-KL-DIM"));
  EXPECT_FALSE(method_uses_dim("VM-VIC"));
  EXPECT_FALSE(method_uses_dim("-DIM"));
  EXPECT_FALSE(method_uses_dim("VM-DIM-KL"));
  EXPECT_FALSE(method_uses_dim(""));
}

TEST(HqpControllerConfig, RejectsBadConfiguration) {
  const imacatch::test::TestArm arm;
  {
    const std::unique_ptr<RobotModel> owned = arm.make();
    RobotModel& model = *owned;
    HqpControllerConfig c;
    c.dim = true;
    EXPECT_THROW(HqpController(c, model, nullptr), std::invalid_argument);
    EXPECT_THROW(HqpController(c, model, &model), std::invalid_argument);
    c = HqpControllerConfig{};
    c.dt_s = 0;
    EXPECT_THROW(HqpController(c, model), std::invalid_argument);
    c = HqpControllerConfig{};
    c.dim_task.gain = -1;
    EXPECT_THROW(HqpController(c, model), std::invalid_argument);
    // Non-finite input: a status, no throw, q* held.
    c = HqpControllerConfig{};
    HqpController ctrl(c, model);
    CartesianReference ref;
    model.update(kQ0, Vec7::Zero());
    ref.x_d = model.catch_position();
    ref.R_d = model.catch_rotation();
    EXPECT_EQ(ctrl.update(kQ0, Vec7::Zero(), ref), ControllerStatus::ok);
    Vec7 bad = kQ0;
    bad(2) = std::nan("");
    const Vec7 held = ctrl.q_star();
    EXPECT_EQ(ctrl.update(bad, Vec7::Zero(), ref), ControllerStatus::invalid_input);
    EXPECT_EQ(ctrl.q_star(), held);
    EXPECT_TRUE(ctrl.torque().allFinite());
  }
}

}  // namespace

// The analytic gradient of the inverse reflected mass 1/m_u (the test arm's model) against central
// differences of evaluate_dim, at q0 and at random configurations around it, for several u.
TEST_F(DimTest, ReflectedMassAnalyticGradientMatchesCentralDifferences) {
  RobotModel& model = *model_;
  RobotModel& probe = *scratch_;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> dq(-0.4, 0.4);
  // The testbed's start pose (sim/testbed.hpp q0).
  const Vec7 q0 = (Vec7() << 1.609690, -0.948165, -1.669117, -2.462592, 1.930682, 1.042681, 0.0).finished();
  double worst = 0.0;
  for (int trial = 0; trial < 12; ++trial) {
    Vec7 q = q0;
    if (trial > 0)
      for (int i = 0; i < 7; ++i) q(i) += dq(rng);
    const Eigen::Vector3d u = trial % 3 == 0 ? Eigen::Vector3d(0, 0, -1)
                                             : Eigen::Vector3d(dq(rng), dq(rng), -1.0).normalized();
    model.update(q, Vec7::Zero());
    Vec7 g;
    ASSERT_TRUE(model.inverse_reflected_mass_gradient(u, g));
    const double h = 1e-6;
    for (int i = 0; i < 7; ++i) {
      Vec7 qp = q, qm = q;
      qp(i) += h;
      qm(i) -= h;
      probe.update(qp, Vec7::Zero());
      const double fp = 1.0 / evaluate_dim(probe, u).m_u;
      probe.update(qm, Vec7::Zero());
      const double fm = 1.0 / evaluate_dim(probe, u).m_u;
      const double fd = (fp - fm) / (2 * h);
      const double err = std::abs(g(i) - fd) / std::max(1e-3, g.cwiseAbs().maxCoeff());
      worst = std::max(worst, err);
      EXPECT_LT(err, 1e-6) << "trial " << trial << " joint " << i << ": analytic " << g(i) << " fd " << fd;
    }
  }
  std::printf("[rmm] analytic vs central-difference gradient of 1/m_u: worst relative error %.2e\n", worst);
}

namespace {
// The CLIK rhs of eq:min_kyn_clik computed here from the model's measured state (independent of
// ClikTask's own formula): K_v (xdot_d - xdot_a) + K_p (x_d - x_a) + f xdot_d, orientation error
// from rotation_log.
Vec6 clik_rhs_by_hand(const RobotModel& m, const CartesianReference& r, double f) {
  Vec6 e;
  e.head<3>() = r.x_d - m.catch_position();
  e.tail<3>() = rotation_log(r.R_d * m.catch_rotation().transpose());
  return r.K_v.cwiseProduct(r.xdot_d - m.catch_velocity()) + r.K_p.cwiseProduct(e) + f * r.xdot_d;
}
}  // namespace

TEST_F(DimTest, ClikSpeedCapsScaleEachTwistPartToItsCapKeepingItsDirection) {
  model_->update(kQ0, Vec7::Zero());
  CartesianReference ref;
  ref.x_d = model_->catch_position() + Eigen::Vector3d(0.01, -0.02, 0.005);  // 45 * 0.023 = 1.0 m/s
  ref.R_d = Eigen::AngleAxisd(0.08, Eigen::Vector3d(1, 1, 0).normalized()) * model_->catch_rotation();  // 3.6 rad/s
  ref.xdot_d << 0.3, 0.0, -0.4, 0.0, 0.0, 0.0;
  const Vec6 raw = clik_rhs_by_hand(*model_, ref, 1.0);
  ASSERT_GT(raw.tail<3>().norm(), 3.0);
  ASSERT_LT(raw.head<3>().norm(), 2.0);
  Eigen::MatrixXd A(6, 7);
  Eigen::VectorXd b(6);
  ClikTask uncapped(1.0);
  uncapped.fill_level(*model_, ref, A, b);
  EXPECT_LT((b - raw).norm(), 1e-12);
  EXPECT_FALSE(uncapped.speed_capped());
  // Angular cap 2.25 rad/s: the angular part is scaled to 2.25 along its own direction; the
  // linear part (below its 2 m/s cap) is untouched.
  ClikTask capped(1.0, 2.0, 2.25);
  capped.fill_level(*model_, ref, A, b);
  EXPECT_TRUE(capped.speed_capped());
  EXPECT_NEAR(b.tail<3>().norm(), 2.25, 1e-12);
  EXPECT_LT((b.tail<3>().normalized() - raw.tail<3>().normalized()).norm(), 1e-12);
  EXPECT_LT((b.head<3>() - raw.head<3>()).norm(), 1e-12);
  // Linear cap below the linear part: scaled the same way.
  ClikTask lin(1.0, 0.5, 10.0);
  lin.fill_level(*model_, ref, A, b);
  EXPECT_NEAR(b.head<3>().norm(), 0.5, 1e-12);
  EXPECT_LT((b.head<3>().normalized() - raw.head<3>().normalized()).norm(), 1e-12);
  EXPECT_LT((b.tail<3>() - raw.tail<3>()).norm(), 1e-12);
  EXPECT_THROW(ClikTask(0.0, 0.0, 1.0), imacatch::ConfigError);
  EXPECT_THROW(ClikTask(0.0, 1.0, -2.0), imacatch::ConfigError);
}
