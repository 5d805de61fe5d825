#pragma once
// The paper's method names (sec:experiments): PRC-POC[-DIM].
//   PRC  FP  fixed position: go to the predicted catching point, wait with zero velocity
//        VM  velocity matching, eq:general_QP_formulation
//   POC  KL, KH  constant stiffness (IC with K_L / K_H)
//        SIC     K_H until the impact, then K_L
//        VIC     learned variable stiffness, alg:stiff
//   -DIM the DIM level eq:min_mi_index in the HQP controller
// Every method runs the POC planner after the impact (for FP its catch velocity is zero, so
// eq:final_point keeps the basket at the catching point). HOLD (not in the paper): the robot
// holds its start configuration under the joint impedance alone.
#include <string>

namespace imacatch::catcher {

enum class PrcPlanner { none, fixed_position, velocity_matching };
enum class PocStiffness { hold, low, high, switched, variable };

struct MethodSpec {
  std::string name = "HOLD";
  PrcPlanner prc = PrcPlanner::none;
  PocStiffness poc = PocStiffness::hold;
  bool dim = false;
  bool is_hold() const noexcept { return prc == PrcPlanner::none; }
};

// Throws std::invalid_argument naming the method for an unknown name.
MethodSpec parse_method(const std::string& name);

}  // namespace imacatch::catcher
