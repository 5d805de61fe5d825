#pragma once
// What the planners (PRC velocity matching, POC cubic + stiffness) hand to the HQP controller
// every 1 ms tick (DESIGN.md data flow: "reference x_d, xdot_d, K_p, u").
#include <Eigen/Core>

#include "imacatch/control/robot_model.hpp"

namespace imacatch::control {

struct CartesianReference {
  Eigen::Vector3d x_d = Eigen::Vector3d::Zero();           // desired catching-point position (m)
  Eigen::Matrix3d R_d = Eigen::Matrix3d::Identity();       // desired orientation (world)
  Vec6 xdot_d = Vec6::Zero();                              // desired twist: linear (m/s), angular (rad/s)
  Vec6 K_p = Vec6::Constant(45.0);                         // eq:min_kyn_clik K_p (1/s), diagonal
  Vec6 K_v = Vec6::Constant(1.0);                          // eq:min_kyn_clik K_v (-), diagonal
  // Impact direction u (eq:dm_index, eq:rmm_def): the object's velocity direction at the catching
  // point, linear part only (the angular part of u is zero). Any length > 0; normalised inside.
  Eigen::Vector3d u = Eigen::Vector3d(0.0, 0.0, -1.0);
  // Whether the DIM level acts this tick (only meaningful if the stack was built with DIM).
  bool dim_enabled = true;
};

}  // namespace imacatch::control
