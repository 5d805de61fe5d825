#include "imacatch/error.hpp"
#include "imacatch/control/dim_task.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace imacatch::control {

namespace {

Vec6 linear_direction(const Eigen::Vector3d& uv) noexcept {
  Vec6 u6 = Vec6::Zero();
  u6.head<3>() = uv;
  return u6;
}

// eq:dm_index, w_fd = |M J^+ u|^2, for the three weighted pseudo-inverses (DimInverse). MinvJt =
// M^-1 J^T and Linv = J M^-1 J^T are shared with m_u. NaN when a Gram matrix is singular.
double dm_index(const Mat7& M, const Jacobian& J, const Eigen::Matrix<double, 7, 6>& MinvJt,
                const Eigen::Matrix<double, 6, 6>& Linv, const Vec6& u6, DimInverse inverse) noexcept {
  const double nan = std::nan("");
  if (inverse == DimInverse::dynamic) {  // J^+ = M^-1 J^T Lambda: M J^+ u = J^T Lambda u
    const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt6(Linv);
    if (llt6.info() != Eigen::Success) return nan;
    return (J.transpose() * llt6.solve(u6)).squaredNorm();
  }
  if (inverse == DimInverse::momentum) {  // w = u^T (J M^-2 J^T)^-1 u
    const Eigen::Matrix<double, 6, 6> G = MinvJt.transpose() * MinvJt;  // J M^-2 J^T (M symmetric)
    const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt6(G);
    if (llt6.info() != Eigen::Success) return nan;
    return u6.dot(llt6.solve(u6));
  }
  const Eigen::Matrix<double, 6, 6> JJt = J * J.transpose();  // Moore-Penrose
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt6(JJt);
  if (llt6.info() != Eigen::Success) return nan;
  return (M * (J.transpose() * llt6.solve(u6))).squaredNorm();
}

}  // namespace

const char* to_string(DimInverse inverse) noexcept {
  switch (inverse) {
    case DimInverse::dynamic: return "dynamic";
    case DimInverse::momentum: return "momentum";
    case DimInverse::kinematic: return "kinematic";
  }
  return "dynamic";
}

// eq:dm_index with the chosen pseudo-inverse, and eq:rmm_def.
DimValue evaluate_dim(const RobotModel& model, const Eigen::Vector3d& u_in, DimInverse inverse) noexcept {
  DimValue out;
  const double un = u_in.norm();
  if (!(un > 0.0) || !std::isfinite(un)) return out;
  const Eigen::Vector3d uv = u_in / un;
  const Mat7& M = model.mass();
  const Jacobian& J = model.jacobian();
  const Eigen::LLT<Mat7> llt(M);
  if (llt.info() != Eigen::Success) return out;
  const Eigen::Matrix<double, 7, 6> MinvJt = llt.solve(J.transpose());
  const Eigen::Matrix<double, 6, 6> Linv = J * MinvJt;  // Lambda^-1 = J M^-1 J^T
  out.w_fd = dm_index(M, J, MinvJt, Linv, linear_direction(uv), inverse);
  const double inv_mu = uv.dot(Linv.topLeftCorner<3, 3>() * uv);  // u^T Lambda_v^-1 u
  out.m_u = inv_mu > 0.0 ? 1.0 / inv_mu : 0.0;
  out.ok = std::isfinite(out.w_fd) && inv_mu > 0.0;
  return out;
}

double objective_value(const DimValue& v, ImpactObjective objective) noexcept {
  if (!v.ok) return std::nan("");
  return objective == ImpactObjective::rmm ? 1.0 / v.m_u : v.w_fd;
}

DynamicImpactMeasureTask::DynamicImpactMeasureTask(const DimTaskConfig& cfg) : cfg_(cfg) {
  if (!std::isfinite(cfg.gain) || cfg.gain < 0.0) throw ConfigError("DimTaskConfig.gain", "must be finite and >= 0");
  if (!std::isfinite(cfg.fd_step_rad) || cfg.fd_step_rad <= 0.0 || cfg.fd_step_rad > 1e-2)
    throw ConfigError("DimTaskConfig.fd_step_rad", "must be in (0, 1e-2]");
  if (cfg.components_per_tick < 1 || cfg.components_per_tick > 7)
    throw ConfigError("DimTaskConfig.components_per_tick", "must be in 1..7");
}

bool DynamicImpactMeasureTask::gradient(RobotModel& scratch, const Vec7& q, const Eigen::Vector3d& u, double w0,
                                        Vec7& grad) const noexcept {
  if (!gradient_components(scratch, q, u, w0, 0, 7, grad)) {
    grad.setZero();
    return false;
  }
  return true;
}

bool DynamicImpactMeasureTask::gradient_components(RobotModel& scratch, const Vec7& q, const Eigen::Vector3d& u,
                                                   double w0, int first, int count, Vec7& grad) const noexcept {
  const double h = cfg_.fd_step_rad;
  const Vec7 zero = Vec7::Zero();
  Vec7 qh = q;
  for (int c = 0; c < count; ++c) {
    const int i = ((first + c) % 7 + 7) % 7;
    qh(i) = q(i) + h;
    scratch.update(qh, zero);
    const DimValue wp = evaluate_dim(scratch, u, cfg_.inverse);
    double wm_val = w0;
    double denom = h;
    bool ok = wp.ok;
    if (cfg_.central_differences) {
      qh(i) = q(i) - h;
      scratch.update(qh, zero);
      const DimValue wm = evaluate_dim(scratch, u, cfg_.inverse);
      ok = ok && wm.ok;
      wm_val = objective_value(wm, cfg_.objective);
      denom = 2.0 * h;
    }
    qh(i) = q(i);
    if (!ok) return false;
    grad(i) = (objective_value(wp, cfg_.objective) - wm_val) / denom;
  }
  return true;
}

// eq:min_mi_index as least squares: |dt grad^T qdot - w|^2, plus the damping lambda |qdot|^2.
void DynamicImpactMeasureTask::fill_level(const Vec7& grad, double w, double dt, Eigen::Ref<Eigen::MatrixXd> A,
                                          Eigen::Ref<Eigen::VectorXd> b) const noexcept {
  A.row(0) = dt * grad.transpose();
  b(0) = w;
  const double lambda = cfg_.gain > 0.0 ? dt * w * w / cfg_.gain : 0.0;
  const double s = std::sqrt(lambda);
  for (int r = 1; r < kRows; ++r) {
    for (int c = 0; c < 7; ++c) A(r, c) = (c == r - 1) ? s : 0.0;
    b(r) = 0.0;
  }
}

void DynamicImpactMeasureTask::clear_level(Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::VectorXd> b) noexcept {
  A.setZero();
  b.setZero();
}

}  // namespace imacatch::control
