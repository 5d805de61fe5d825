// The rigid-arm plant against physics: the free (unactuated, undamped) arm conserves energy
// computed independently from the DH chain and PANDA.md's masses (tests/control/panda_dh.hpp);
// gravity compensation and a balanced external force leave it at rest; its step allocates nothing.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "imacatch/model/rigid_arm_plant.hpp"
#include "panda_dh.hpp"

namespace {

using imacatch::control::Vec7;
using imacatch::model::RigidArmPlant;
using imacatch::model::RigidArmPlantConfig;

const Vec7 kQ0 = (Vec7() << 1.245384, 1.140781, -1.392532, -2.084412, -1.878111, 1.218334, -0.449247).finished();

double energy(const RigidArmPlant& p) {
  const double kinetic = 0.5 * p.dq().dot(p.model().mass() * p.dq());
  return kinetic + imacatch::test::potential_energy(p.q());
}

TEST(RigidArmPlant, FreeArmConservesEnergy) {
  RigidArmPlantConfig cfg;
  cfg.damping_Nms.setZero();
  cfg.physics_dt_s = 1e-4;
  RigidArmPlant plant(imacatch::model::panda_parameters(), cfg, kQ0);
  const double e0 = energy(plant);
  double worst = 0.0, kinetic_max = 0.0;
  for (int k = 0; k < 300; ++k) {  // 0.3 s of free fall under gravity
    plant.step(Vec7::Zero(), 0.001);
    worst = std::max(worst, std::abs(energy(plant) - e0));
    kinetic_max = std::max(kinetic_max, 0.5 * plant.dq().dot(plant.model().mass() * plant.dq()));
  }
  EXPECT_GT(kinetic_max, 1.0);             // the arm really falls: > 1 J of kinetic energy
  EXPECT_LT(worst, 2e-3 * kinetic_max);    // first-order integrator: drift O(dt)
  std::printf("[plant] free fall 0.3 s: kinetic max %.3f J, energy drift %.2e J\n", kinetic_max, worst);
}

TEST(RigidArmPlant, GravityCompensationAndBalancedForceHoldThePose) {
  RigidArmPlant plant(imacatch::model::panda_parameters(), RigidArmPlantConfig{}, kQ0);
  const Eigen::Vector3d f(3.0, -2.0, -10.0);  // e.g. a resting 1 kg load on the basket
  for (int k = 0; k < 500; ++k) {
    const auto& m = plant.model();
    const Vec7 tau = m.gravity() - m.jacobian().topRows<3>().transpose() * f;
    plant.step(tau, 0.001, f);
  }
  EXPECT_LT((plant.q() - kQ0).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(plant.time_s(), 0.5, 1e-9);
}

TEST(RigidArmPlant, ClampsToTheMotorRangeAndAllocatesNothing) {
  RigidArmPlant plant(imacatch::model::panda_parameters(), RigidArmPlantConfig{}, kQ0);
  plant.step(Vec7::Constant(500.0), 0.001);
  EXPECT_EQ(plant.applied_torque(), (Vec7() << 87, 87, 87, 87, 12, 12, 12).finished());
  imacatch::test::AllocationScope scope;
  for (int k = 0; k < 100; ++k) plant.step(plant.model().gravity(), 0.001);
  EXPECT_EQ(scope.count(), 0u);
}

TEST(RigidArmPlant, RejectsBadConfiguration) {
  RigidArmPlantConfig cfg;
  cfg.physics_dt_s = 0.0;
  EXPECT_THROW(RigidArmPlant(imacatch::model::panda_parameters(), cfg, kQ0), std::invalid_argument);
  cfg = RigidArmPlantConfig{};
  cfg.torque_limit_Nm(4) = -1.0;
  EXPECT_THROW(RigidArmPlant(imacatch::model::panda_parameters(), cfg, kQ0), std::invalid_argument);
}

}  // namespace
