#pragma once
// The robot model the control and pipeline tests run on: the testbed's MuJoCo model
// (models/panda_basket.xml) when the build has MuJoCo, the analytic Panda otherwise. Both carry
// the same parameters and agree to 1e-9 (tests/model), so one test body checks either.
#include <memory>
#include <stdexcept>
#include <string>

#include "imacatch/model/analytic_panda_model.hpp"
#include "test_paths.hpp"
// IMACATCH_TEST_FORCE_ANALYTIC: run a test body on the analytic model in a MuJoCo build too.
#if defined(IMACATCH_TEST_WITH_MUJOCO) && !defined(IMACATCH_TEST_FORCE_ANALYTIC)
#define IMACATCH_TEST_ARM_MUJOCO 1
#endif
#ifdef IMACATCH_TEST_ARM_MUJOCO
#include <mujoco/mujoco.h>

#include "imacatch/model/mujoco_robot_model.hpp"
#endif

namespace imacatch::test {

class TestArm {
public:
  TestArm() {
#ifdef IMACATCH_TEST_ARM_MUJOCO
    char err[1024] = {0};
    const std::string file = (model_dir() / "panda_basket.xml").string();
    m_ = mj_loadXML(file.c_str(), nullptr, err, sizeof(err));
    if (m_ == nullptr) throw std::runtime_error("TestArm: " + file + ": " + err);
#endif
  }
  ~TestArm() {
#ifdef IMACATCH_TEST_ARM_MUJOCO
    if (m_ != nullptr) mj_deleteModel(m_);
#endif
  }
  TestArm(const TestArm&) = delete;
  TestArm& operator=(const TestArm&) = delete;

  std::unique_ptr<control::RobotModel> make() const {
#ifdef IMACATCH_TEST_ARM_MUJOCO
    return std::make_unique<model::MujocoRobotModel>(m_);
#else
    return std::make_unique<model::AnalyticPandaModel>();
#endif
  }
  static const char* name() {
#ifdef IMACATCH_TEST_ARM_MUJOCO
    return "MuJoCo";
#else
    return "analytic";
#endif
  }

private:
#ifdef IMACATCH_TEST_ARM_MUJOCO
  mjModel* m_ = nullptr;
#endif
};

}  // namespace imacatch::test
