#include "imacatch/model/reflected_mass_gradient.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace imacatch::model {

namespace {

constexpr int kDofs = 7;

// suffix.col(i) = sum_{k>=i} y_k J.col(k).
Mat37 suffix_sums(const Mat37& J, const control::Vec7& y) {
  Mat37 s;
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();
  for (int i = kDofs - 1; i >= 0; --i) {
    acc += y(i) * J.col(i);
    s.col(i) = acc;
  }
  return s;
}

// d/dq_i (J y) of a point: z_i x suffix_i + prefix_i x J_i.
Eigen::Vector3d point_velocity_derivative(const Eigen::Vector3d& z_i, const Eigen::Vector3d& suffix,
                                          const Eigen::Vector3d& prefix_axes, const Eigen::Vector3d& J_i) {
  return z_i.cross(suffix) + prefix_axes.cross(J_i);
}

}  // namespace

bool InverseReflectedMassGradient::begin(const control::Mat7& M, const control::Jacobian& J, const Eigen::Vector3d& u_in,
                                         control::Vec7& grad) noexcept {
  const double un = u_in.norm();
  if (!(un > 0.0) || !std::isfinite(un)) return false;
  const Eigen::Vector3d u = u_in / un;
  const Eigen::LLT<control::Mat7> llt(M);
  if (llt.info() != Eigen::Success) return false;
  const Mat37 Jv = J.topRows<3>();
  axes_ = J.bottomRows<3>();
  y_ = llt.solve(Jv.transpose() * u);
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();
  for (int i = 0; i < kDofs; ++i) {
    prefix_.col(i) = acc;
    acc += y_(i) * axes_.col(i);
  }
  const Mat37 Sv = suffix_sums(Jv, y_);
  for (int i = 0; i < kDofs; ++i)
    grad(i) = 2.0 * u.dot(point_velocity_derivative(axes_.col(i), Sv.col(i), prefix_.col(i), Jv.col(i)));
  return true;
}

void InverseReflectedMassGradient::add_body(double mass, const Mat37& Jc, const Mat37& Jw,
                                            const Eigen::Matrix3d& inertia_world, control::Vec7& grad) const noexcept {
  const Eigen::Vector3d v = Jc * y_, w = Jw * y_, Iw = inertia_world * w;
  const Mat37 Sc = suffix_sums(Jc, y_), Sw = suffix_sums(Jw, y_);
  for (int i = 0; i < kDofs; ++i) {
    if (Jw.col(i).isZero(0.0)) continue;  // joint i is not above the body
    const Eigen::Vector3d& z = axes_.col(i);
    const Eigen::Vector3d dv = point_velocity_derivative(z, Sc.col(i), prefix_.col(i), Jc.col(i));
    const Eigen::Vector3d dw = z.cross(Sw.col(i));
    grad(i) -= 2.0 * mass * v.dot(dv) + 2.0 * Iw.dot(dw) - 2.0 * z.dot(w.cross(Iw));
  }
}

}  // namespace imacatch::model
