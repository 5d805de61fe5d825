#include "imacatch/error.hpp"
#include "imacatch/control/clik_task.hpp"

#include <cmath>
#include <stdexcept>

namespace imacatch::control {

ClikTask::ClikTask(double velocity_feedforward, double linear_speed_max, double angular_speed_max)
    : feedforward_(velocity_feedforward), linear_max_(linear_speed_max), angular_max_(angular_speed_max) {
  if (!std::isfinite(velocity_feedforward))
    throw ConfigError("ClikTask.velocity_feedforward", "must be finite");
  if (!(linear_speed_max > 0.0)) throw ConfigError("ClikTask.linear_speed_max", "must be > 0");
  if (!(angular_speed_max > 0.0)) throw ConfigError("ClikTask.angular_speed_max", "must be > 0");
}

namespace {
// Scales v down to norm `cap` (direction kept); true if it did.
bool cap_norm(Eigen::Ref<Eigen::Vector3d> v, double cap) noexcept {
  const double n = v.norm();
  if (!(n > cap)) return false;
  v *= cap / n;
  return true;
}
}  // namespace

// eq:min_kyn_clik
void ClikTask::fill_level(const RobotModel& model, const CartesianReference& ref, Eigen::Ref<Eigen::MatrixXd> A,
                          Eigen::Ref<Eigen::VectorXd> b) noexcept {
  error_.head<3>() = ref.x_d - model.catch_position();
  error_.tail<3>() = orientation_.update(ref.R_d, model.catch_rotation());
  const Vec6& xdot_a = model.catch_velocity();
  rhs_ = ref.K_v.cwiseProduct(ref.xdot_d - xdot_a) + ref.K_p.cwiseProduct(error_) + feedforward_ * ref.xdot_d;
  const bool lin = cap_norm(rhs_.head<3>(), linear_max_);
  const bool ang = cap_norm(rhs_.tail<3>(), angular_max_);
  capped_ = lin || ang;
  A = model.jacobian();
  b = rhs_;
}

}  // namespace imacatch::control
