// The analytic Panda against the MuJoCo adapter on the same parameters, to 1e-9: mass matrix,
// bias and gravity torques, catching-point pose, Jacobian, velocity, dJ/dt dq and the analytic
// reflected-mass gradient, at random states; the published-number defaults (panda_parameters())
// against the ones read back from models/panda_basket.xml; and the adapter's own checks.
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "imacatch/model/analytic_panda_model.hpp"
#include "imacatch/model/mujoco_robot_model.hpp"
#include "panda_dh.hpp"
#include "test_paths.hpp"

namespace {

using imacatch::control::Vec7;
using imacatch::model::AnalyticPandaModel;
using imacatch::model::MujocoRobotModel;
using imacatch::model::PandaParameters;

class MujocoAdapterTest : public ::testing::Test {
protected:
  void SetUp() override {
    char err[1024] = {0};
    const std::string file = (imacatch::test::model_dir() / "panda_basket.xml").string();
    m_ = mj_loadXML(file.c_str(), nullptr, err, sizeof(err));
    ASSERT_NE(m_, nullptr) << err;
  }
  void TearDown() override {
    if (m_) mj_deleteModel(m_);
  }
  Vec7 random_q() {
    const Vec7 lo = (Vec7() << -2.8, -1.7, -2.8, -3.0, -2.8, 0.0, -2.8).finished();
    const Vec7 hi = (Vec7() << 2.8, 1.7, 2.8, -0.1, 2.8, 3.7, 2.8).finished();
    Vec7 q;
    for (int i = 0; i < 7; ++i) q(i) = std::uniform_real_distribution<double>(lo(i), hi(i))(rng_);
    return q;
  }
  Vec7 random_dq() {
    Vec7 v;
    for (int i = 0; i < 7; ++i) v(i) = std::uniform_real_distribution<double>(-2.0, 2.0)(rng_);
    return v;
  }
  // Every quantity of the interface, absolute error scaled by max(1, |reference|).
  void expect_equal_models(const PandaParameters& p, double tol) {
    MujocoRobotModel mj(m_);
    AnalyticPandaModel an(p);
    double worst = 0.0;
    auto check = [&worst, tol](const auto& a, const auto& b, const char* what, int trial) {
      const double err = (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
      worst = std::max(worst, err);
      EXPECT_LT(err, tol) << what << " at trial " << trial;
    };
    for (int trial = 0; trial < 40; ++trial) {
      const Vec7 q = random_q(), dq = random_dq();
      mj.update(q, dq);
      an.update(q, dq);
      check(an.mass(), mj.mass(), "M", trial);
      check(an.bias(), mj.bias(), "C dq + g", trial);
      check(an.gravity(), mj.gravity(), "g", trial);
      check(an.jacobian(), mj.jacobian(), "J", trial);
      check(an.jdot_qdot(), mj.jdot_qdot(), "dJ/dt dq", trial);
      check(an.catch_position(), mj.catch_position(), "catch position", trial);
      check(an.catch_rotation(), mj.catch_rotation(), "catch rotation", trial);
      check(an.catch_velocity(), mj.catch_velocity(), "catch velocity", trial);
      check(an.armature(), mj.armature(), "armature", trial);
      Vec7 ga, gm;
      const Eigen::Vector3d u = Eigen::Vector3d(random_dq()(0), random_dq()(1), -2.0).normalized();
      ASSERT_TRUE(an.inverse_reflected_mass_gradient(u, ga));
      ASSERT_TRUE(mj.inverse_reflected_mass_gradient(u, gm));
      check(ga, gm, "d(1/m_u)/dq", trial);
    }
    std::printf("[model] analytic vs MuJoCo: worst scaled error %.2e\n", worst);
  }
  mjModel* m_ = nullptr;
  std::mt19937 rng_{7};
};

TEST_F(MujocoAdapterTest, AnalyticModelEqualsMujocoOnTheModelsOwnParameters) {
  expect_equal_models(imacatch::model::panda_parameters_from_mujoco(m_), 1e-9);
}

TEST_F(MujocoAdapterTest, PublishedDefaultsAreTheModelFilesNumbers) {
  const PandaParameters mj = imacatch::model::panda_parameters_from_mujoco(m_);
  const PandaParameters p = imacatch::model::panda_parameters();
  for (int i = 0; i < 7; ++i) {
    const auto& a = p.joints[static_cast<std::size_t>(i)];
    const auto& b = mj.joints[static_cast<std::size_t>(i)];
    EXPECT_NEAR(a.a_m, b.a_m, 1e-12) << i;
    EXPECT_NEAR(a.d_m, b.d_m, 1e-12) << i;
    EXPECT_NEAR(a.alpha_rad, b.alpha_rad, 1e-12) << i;
    const auto& la = p.links[static_cast<std::size_t>(i)];
    const auto& lb = mj.links[static_cast<std::size_t>(i)];
    EXPECT_NEAR(la.mass_kg, lb.mass_kg, 1e-9) << "link " << i + 1;
    EXPECT_LT((la.com_m - lb.com_m).norm(), 1e-9) << "link " << i + 1;
    // MuJoCo's compiler stores fullinertia diagonalised (principal moments + iquat); its eigen
    // solve reproduces the published tensor to ~2e-8 kg m^2 (measured), not to round-off.
    EXPECT_LT((la.inertia_kgm2 - lb.inertia_kgm2).norm(), 1e-7) << "link " << i + 1;
  }
  // Link 7 carries the end effector: 0.35973 kg + 0.47 kg (PANDA.md: basket + sensor).
  EXPECT_NEAR(p.links[6].mass_kg, 0.35973 + 0.47, 1e-9);
  EXPECT_LT((p.catch_point_in_link7.matrix() - mj.catch_point_in_link7.matrix()).norm(), 1e-12);
  EXPECT_EQ(p.armature_kgm2, mj.armature_kgm2);
  expect_equal_models(p, 1e-7);  // the same ~2e-8 of the compiled inertias, propagated
}

TEST_F(MujocoAdapterTest, LinkFramesAreTheModifiedDhChain) {
  mjData* d = mj_makeData(m_);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec7 q = random_q();
    for (int i = 0; i < 7; ++i) d->qpos[i] = q(i);
    mj_kinematics(m_, d);
    const auto f = imacatch::test::dh_frames(q);
    for (int i = 1; i <= 7; ++i) {
      const int b = mj_name2id(m_, mjOBJ_BODY, ("link" + std::to_string(i)).c_str());
      const Eigen::Vector3d p(d->xpos[3 * b], d->xpos[3 * b + 1], d->xpos[3 * b + 2]);
      EXPECT_LT((p - f[static_cast<std::size_t>(i)].translation()).norm(), 1e-9) << "link " << i;
    }
  }
  mj_deleteData(d);
}

TEST_F(MujocoAdapterTest, RejectsModelWithoutCatchSite) {
  EXPECT_THROW(MujocoRobotModel(m_, "no_such_site"), std::runtime_error);
  EXPECT_THROW(imacatch::model::panda_parameters_from_mujoco(m_, "no_such_site"), std::runtime_error);
}

TEST(AnalyticPandaModel, RejectsNonPhysicalParameters) {
  PandaParameters p = imacatch::model::panda_parameters();
  p.links[3].mass_kg = 0.0;
  EXPECT_THROW(AnalyticPandaModel{p}, std::invalid_argument);
  p = imacatch::model::panda_parameters();
  p.armature_kgm2(2) = -0.1;
  EXPECT_THROW(AnalyticPandaModel{p}, std::invalid_argument);
}

}  // namespace
