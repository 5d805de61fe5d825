#pragma once
// The problem view shared by the dense QP solvers (DenseQp, InteriorPointQp):
//   minimise 1/2 x'Hx + g'x   s.t.  lb <= x <= ub,   bl <= A x <= bu
#include <Eigen/Core>

namespace imacatch::qp {

// Read-only view of one problem; sizes n = H.rows(), m = A.rows() up to the capacity.
struct QpView {
  Eigen::Ref<const Eigen::MatrixXd> H;
  Eigen::Ref<const Eigen::VectorXd> g;
  Eigen::Ref<const Eigen::VectorXd> lb;
  Eigen::Ref<const Eigen::VectorXd> ub;
  Eigen::Ref<const Eigen::MatrixXd> A;  // m x n (m may be 0)
  Eigen::Ref<const Eigen::VectorXd> bl;
  Eigen::Ref<const Eigen::VectorXd> bu;
};

}  // namespace imacatch::qp
