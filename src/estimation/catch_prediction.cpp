// Catch prediction: descending crossing of the catching plane and its uncertainty
// (see catch_prediction.hpp for the propagation).
#include "imacatch/estimation/catch_prediction.hpp"

#include <cmath>

namespace imacatch::estimation {

template <int N>
CatchPrediction predict_catch(const BallisticKalmanFilter<N>& kf, double t_now,
                              const CatchConfig& c) noexcept {
  using Filter = BallisticKalmanFilter<N>;
  CatchPrediction out;
  out.measurements = kf.accepted_count();
  const int iz = kf.index_of_axis(2);
  if (!kf.started() || iz < 0) return out;  // no_estimate
  const typename Filter::State& x = kf.x();
  const double g = kf.config().gravity_mps2;
  const double h = c.catch_height_m + c.ball_radius_m;  // plane of the ball's centre
  const double pz = x(2 * iz), vz = x(2 * iz + 1);
  // z(tau) = pz + vz tau - g tau^2 / 2 = h, later (descending) root.
  const double disc = vz * vz + 2.0 * g * (pz - h);
  double tau = 0.0;
  if (g > 0.0) {
    if (disc < 0.0) {
      out.status = CatchStatus::never_reaches_height;
      return out;
    }
    tau = (vz + std::sqrt(disc)) / g;
  } else {
    tau = vz < 0.0 ? (h - pz) / vz : -1.0;
  }
  if (!(tau >= 0.0) || tau > c.max_horizon_s) {
    out.status = CatchStatus::never_reaches_height;
    return out;
  }
  typename Filter::State xt;
  typename Filter::Covariance Pt;
  kf.predict(kf.time() + tau, xt, Pt);
  const double s = std::max(-xt(2 * iz + 1), 1e-9);  // descending speed at the plane
  // J = I + xdot(tau) e_z' / s, with xdot = [velocities; accelerations] of the state.
  typename Filter::State xdot;
  for (int j = 0; j < N; ++j) {
    xdot(2 * j) = xt(2 * j + 1);
    xdot(2 * j + 1) = kf.axes()[j] == 2 ? -g : 0.0;
  }
  typename Filter::Covariance J = Filter::Covariance::Identity();
  J.col(2 * iz) += xdot / s;
  const typename Filter::Covariance Pc = J * Pt * J.transpose();
  out.sigma_t_c = std::sqrt(std::max(Pt(2 * iz, 2 * iz), 0.0)) / s;
  out.t_c = kf.time() + tau;
  out.time_to_catch = out.t_c - t_now;
  out.ball_position = c.unobserved_position;
  out.velocity.setZero();
  for (int j = 0; j < N; ++j) {
    const int a = kf.axes()[j];
    out.ball_position(a) = xt(2 * j);
    out.velocity(a) = xt(2 * j + 1);
    for (int k = 0; k < N; ++k) {
      const int b = kf.axes()[k];
      out.covariance(a, b) = Pc(2 * j, 2 * k);
      out.covariance(a, 3 + b) = Pc(2 * j, 2 * k + 1);
      out.covariance(3 + a, b) = Pc(2 * j + 1, 2 * k);
      out.covariance(3 + a, 3 + b) = Pc(2 * j + 1, 2 * k + 1);
    }
  }
  out.ball_position(2) = h;
  out.position = out.ball_position;
  out.position(2) = c.catch_height_m;
  for (int a = 0; a < 2; ++a) {
    if (out.position(a) < c.workspace_min(a) || out.position(a) > c.workspace_max(a)) {
      out.status = CatchStatus::outside_workspace;
      return out;
    }
  }
  double max_sigma_p = 0.0;
  for (int a = 0; a < 3; ++a) max_sigma_p = std::max(max_sigma_p, std::sqrt(std::max(out.covariance(a, a), 0.0)));
  const bool converged = out.measurements >= c.min_measurements && out.sigma_t_c <= c.max_sigma_t_s &&
                         max_sigma_p <= c.max_sigma_position_m;
  out.status = converged ? CatchStatus::ok : CatchStatus::not_converged;
  return out;
}

template CatchPrediction predict_catch<1>(const BallisticKalmanFilter<1>&, double, const CatchConfig&) noexcept;
template CatchPrediction predict_catch<2>(const BallisticKalmanFilter<2>&, double, const CatchConfig&) noexcept;
template CatchPrediction predict_catch<3>(const BallisticKalmanFilter<3>&, double, const CatchConfig&) noexcept;

}  // namespace imacatch::estimation
