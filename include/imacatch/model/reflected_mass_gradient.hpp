#pragma once
// The analytic gradient of the inverse reflected mass mu_u = u^T J_v M^-1 J_v^T u (eq:rmm_def:
// m_u = 1 / mu_u) of a serial chain of hinges, from the bodies' COM Jacobians and inertias. Shared
// by every RobotModel that can list its bodies (the MuJoCo adapter, the analytic Panda).
//
// With y = M^-1 J_v^T u (the joint-velocity jump of a unit impulse along u), mu_u = y^T M y and,
// for fixed y,
//   d mu_u / dq_i = 2 u^T d/dq_i(J_v y) - y^T (dM/dq_i) y.
// M = armature + sum_b (m_b J_cb^T J_cb + J_wb^T I_b J_wb), so
//   y^T (dM/dq_i) y = sum_b 2 m_b v_b . dv_b + 2 (I_b w_b) . dw_b - 2 z_i . (w_b x I_b w_b)
// for every body b downstream of joint i (dI_b/dq_i = [z_i]x I_b - I_b [z_i]x). The velocity
// derivatives of a point follow from rotating everything downstream of joint i about z_i:
//   d/dq_i (J y) = z_i x sum_{k>=i} y_k J_k + (sum_{k<i} y_k z_k) x J_i.
// Real-time: no allocation, no throw.
#include <Eigen/Core>

#include "imacatch/control/robot_model.hpp"

namespace imacatch::model {

using Mat37 = Eigen::Matrix<double, 3, 7>;

class InverseReflectedMassGradient {
public:
  // The catching-point part, from the model's M and catching-point Jacobian (rows 3..5 = joint
  // axes in world). Writes grad; false if M is not positive definite or u is zero.
  bool begin(const control::Mat7& M, const control::Jacobian& J, const Eigen::Vector3d& u, control::Vec7& grad) noexcept;
  // Subtracts one body's y^T (dM/dq) y: its mass, COM Jacobian, angular Jacobian (zero columns for
  // joints not above it) and inertia about its COM in world axes.
  void add_body(double mass, const Mat37& Jc, const Mat37& Jw, const Eigen::Matrix3d& inertia_world,
                control::Vec7& grad) const noexcept;

private:
  control::Vec7 y_ = control::Vec7::Zero();
  Mat37 axes_ = Mat37::Zero();    // z_i
  Mat37 prefix_ = Mat37::Zero();  // sum_{k<i} y_k z_k
};

}  // namespace imacatch::model
