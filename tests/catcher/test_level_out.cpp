// The POC level-out's duration (catcher/level_out.hpp) against closed forms and an independent
// pseudo-inverse (SVD) on the analytic Panda.
#include "imacatch/catcher/level_out.hpp"
#include "imacatch/model/analytic_panda_model.hpp"

#include <Eigen/SVD>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace imacatch::catcher {
namespace {

// A Jacobian whose angular rows are driven by joints 4-6 only (gains c), linear rows by joints 1-3.
control::Jacobian decoupled_jacobian(const Eigen::Vector3d& c) {
  control::Jacobian J = control::Jacobian::Zero();
  J.block<3, 3>(0, 0).setIdentity();
  for (int k = 0; k < 3; ++k) J(3 + k, 3 + k) = c(k);
  return J;
}

TEST(LevelOut, CartesianTermsWhenTheBoxIsWide) {
  control::JointLimitsConfig box;
  box.dq_max.setConstant(1e3);
  box.ddq_max.setConstant(1e4);
  const LevelOutLimits lim;  // 0.15 s, 2.5 rad/s, 25 rad/s^2
  const control::Jacobian J = decoupled_jacobian(Eigen::Vector3d(1, 1, 1));
  // 0.6 rad: 1.5 * 0.6 / 2.5 = 0.36 s, sqrt(6 * 0.6 / 25) = 0.379 s.
  EXPECT_NEAR(level_out_duration(Eigen::Vector3d(0, 0.6, 0), J, box, lim), std::sqrt(6.0 * 0.6 / 25.0), 1e-12);
  // 0.01 rad: Delta t_poc.
  EXPECT_DOUBLE_EQ(level_out_duration(Eigen::Vector3d(0.01, 0, 0), J, box, lim), 0.15);
  EXPECT_DOUBLE_EQ(level_out_duration(Eigen::Vector3d::Zero(), J, box, lim), 0.15);
}

TEST(LevelOut, JointVelocityShareBinds) {
  control::JointLimitsConfig box;  // velocity_scale 0.8
  box.ddq_max.setConstant(1e4);
  const LevelOutLimits lim;
  // Rotation about z through joint 6 with gain 0.25: r_6 = 4 rad/s per rad/s.
  const control::Jacobian J = decoupled_jacobian(Eigen::Vector3d(1, 1, 0.25));
  const double phi = 0.5;
  const double expected = 1.5 * phi * 4.0 / (0.5 * 0.8 * box.dq_max(5));
  EXPECT_NEAR(level_out_duration(Eigen::Vector3d(0, 0, phi), J, box, lim), expected, 1e-12);
}

TEST(LevelOut, RedundantJointsShareTheRate) {
  control::JointLimitsConfig box;
  box.ddq_max.setConstant(1e4);
  const LevelOutLimits lim;
  control::Jacobian J = decoupled_jacobian(Eigen::Vector3d(1, 1, 0.25));
  J(5, 6) = 0.25;  // joint 7 turns about z like joint 6: the min-norm rates split, 2 rad/s each
  const control::Vec7 r = level_out_joint_rates(Eigen::Vector3d(0, 0, 0.5), J);
  EXPECT_NEAR(r(5), -2.0, 1e-12);
  EXPECT_NEAR(r(6), -2.0, 1e-12);
  const double expected = 1.5 * 0.5 * 2.0 / (0.5 * 0.8 * box.dq_max(5));
  EXPECT_NEAR(level_out_duration(Eigen::Vector3d(0, 0, 0.5), J, box, lim), expected, 1e-12);
}

TEST(LevelOut, JointAccelerationShareBinds) {
  control::JointLimitsConfig box;
  box.dq_max.setConstant(1e3);
  const LevelOutLimits lim;
  const control::Jacobian J = decoupled_jacobian(Eigen::Vector3d(0.5, 1, 1));  // x axis: r_4 = 2
  const double phi = 0.4;
  const double expected = std::sqrt(6.0 * phi * 2.0 / (0.5 * box.ddq_max(3)));
  EXPECT_NEAR(level_out_duration(Eigen::Vector3d(phi, 0, 0), J, box, lim), expected, 1e-12);
}

// On the Panda: at the returned T the cubic's peak joint rates (independent pseudo-inverse) stay
// within the share of the box on every joint, and one joint (or a Cartesian term) binds.
TEST(LevelOut, PandaPeakRatesWithinTheShare) {
  model::AnalyticPandaModel panda;
  const control::Vec7 q = (control::Vec7() << -1.75, 1.0, 1.17, -1.81, 2.10, 1.10, -1.68).finished();
  panda.update(q, control::Vec7::Zero());
  const control::Jacobian& J = panda.jacobian();
  const control::JointLimitsConfig box;
  const LevelOutLimits lim;
  const Eigen::Vector3d phi(0.3, -0.35, 0.1);
  const double T = level_out_duration(phi, J, box, lim);
  Eigen::Matrix<double, 6, 1> twist = Eigen::Matrix<double, 6, 1>::Zero();
  twist.tail<3>() = -phi.normalized();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(J), Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd r = svd.solve(Eigen::VectorXd(twist));
  const double w_peak = 1.5 * phi.norm() / T, a_peak = 6.0 * phi.norm() / (T * T);
  double worst = 0.0;
  for (int i = 0; i < 7; ++i) {
    const double v_ratio = std::abs(r(i)) * w_peak / (0.5 * box.velocity_scale * box.dq_max(i));
    const double a_ratio = std::abs(r(i)) * a_peak / (0.5 * box.acceleration_scale * box.ddq_max(i));
    EXPECT_LE(v_ratio, 1.0 + 1e-9) << "joint " << i + 1;
    EXPECT_LE(a_ratio, 1.0 + 1e-9) << "joint " << i + 1;
    worst = std::max({worst, v_ratio, a_ratio});
  }
  const bool cartesian_binds = std::abs(T - std::max({lim.t_min_s, 1.5 * phi.norm() / lim.w_max_radps,
                                                      std::sqrt(6.0 * phi.norm() / lim.a_max_radps2)})) < 1e-12;
  EXPECT_TRUE(cartesian_binds || std::abs(worst - 1.0) < 1e-9) << "worst ratio " << worst;
  EXPECT_GT(T, 0.3);  // this pose's level-out is joint-limited, slower than the Cartesian 0.29 s
}

}  // namespace
}  // namespace imacatch::catcher
