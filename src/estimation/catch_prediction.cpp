// Catch prediction: descending crossing of the catching plane and its uncertainty
// (see catch_prediction.hpp for the propagation).
#include "imacatch/estimation/catch_prediction.hpp"

#include <algorithm>
#include <cmath>

namespace imacatch::estimation {

namespace {

// Later (descending) root tau >= 0 of pz + vz tau - g tau^2 / 2 = h; NaN if there is none.
double descending_time(double pz, double vz, double g, double h) noexcept {
  if (g > 0.0) {
    const double disc = vz * vz + 2.0 * g * (pz - h);
    if (disc < 0.0) return std::nan("");
    const double tau = (vz + std::sqrt(disc)) / g;
    return tau >= 0.0 ? tau : std::nan("");
  }
  return vz < 0.0 && (h - pz) / vz >= 0.0 ? (h - pz) / vz : std::nan("");
}

// Narrow [lo, hi] to the times at which p + v tau stays within [a, b].
void clip_to_slab(double p, double v, double a, double b, double& lo, double& hi) noexcept {
  if (std::abs(v) < 1e-12) {
    if (p < a || p > b) hi = -1.0;  // never inside: empty
    return;
  }
  const double t1 = (a - p) / v, t2 = (b - p) / v;
  lo = std::max(lo, std::min(t1, t2));
  hi = std::min(hi, std::max(t1, t2));
}

// Whether the ball's predicted x-y position tau from now is inside the workspace box.
template <int N>
bool inside_box(const BallisticKalmanFilter<N>& kf, double tau, const CatchConfig& c) noexcept {
  Eigen::Vector2d p = c.unobserved_position.head<2>();
  for (int j = 0; j < N; ++j) {
    const int a = kf.axes()[j];
    if (a < 2) p(a) = kf.x()(2 * j) + kf.x()(2 * j + 1) * tau;
  }
  return (p.array() >= c.workspace_min.head<2>().array()).all() && (p.array() <= c.workspace_max.head<2>().array()).all();
}

// The catching surface (CatchConfig::surface_top_m): the latest tau <= tau_plane on the
// descending branch at which the ball is inside the workspace's x-y box and not above the
// surface's top; NaN if there is none.
template <int N>
double surface_time(const BallisticKalmanFilter<N>& kf, double tau_plane, const CatchConfig& c) noexcept {
  const auto& x = kf.x();
  const int iz = kf.index_of_axis(2);
  const double g = kf.config().gravity_mps2;
  const double pz = x(2 * iz), vz = x(2 * iz + 1);
  double lo = g > 0.0 ? std::max(0.0, vz / g) : 0.0;  // descending: after the apex
  const double t_top = descending_time(pz, vz, g, c.surface_top_m + c.ball_radius_m);
  if (std::isfinite(t_top)) lo = std::max(lo, t_top);
  double hi = tau_plane;
  for (int j = 0; j < N; ++j) {
    const int a = kf.axes()[j];
    if (a < 2) clip_to_slab(x(2 * j), x(2 * j + 1), c.workspace_min(a), c.workspace_max(a), lo, hi);
  }
  for (int a = 0; a < 2; ++a) {  // unobserved axes stand still
    if (kf.index_of_axis(a) < 0 && (c.unobserved_position(a) < c.workspace_min(a) || c.unobserved_position(a) > c.workspace_max(a)))
      hi = -1.0;
  }
  return lo <= hi ? hi : std::nan("");
}

// The reachable catching region's nearest point to p (x-y): inside the workspace box and no
// farther than the reach radius from the base's z axis (pulled radially in, then kept in the box).
Eigen::Vector2d nearest_reachable(const CatchConfig& c, const Eigen::Vector2d& p) noexcept {
  Eigen::Vector2d q = p;
  for (int a = 0; a < 2; ++a) q(a) = std::clamp(q(a), c.workspace_min(a), c.workspace_max(a));
  const double r = q.norm();
  if (c.reach_radius_m > 0.0 && r > c.reach_radius_m) {
    q *= c.reach_radius_m / r;
    for (int a = 0; a < 2; ++a) q(a) = std::clamp(q(a), c.workspace_min(a), c.workspace_max(a));
  }
  return q;
}

// Whether the catching point is in the reachable region (nearest_reachable), or within the
// capture radius of it (CatchConfig::capture_radius_m): then it moves to the region's nearest
// point and the offset from the ball's crossing is recorded. A raised catch lies on the box's
// edge up to round-off.
bool capture(const CatchConfig& c, CatchPrediction& out) noexcept {
  const double edge = out.raised ? 1e-9 : 0.0;
  const Eigen::Vector2d nearest = nearest_reachable(c, out.position.head<2>());
  const double offset = (nearest - out.position.head<2>()).norm();
  if (offset <= edge) return true;
  if (offset > c.capture_radius_m) return false;
  out.position.head<2>() = nearest;
  out.capture_offset_m = offset;
  return true;
}

}  // namespace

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
  double h = c.catch_height_m + c.ball_radius_m;  // plane of the ball's centre
  const double pz = x(2 * iz), vz = x(2 * iz + 1);
  // z(tau) = pz + vz tau - g tau^2 / 2 = h, later (descending) root.
  double tau = descending_time(pz, vz, g, h);
  if (!(tau >= 0.0) || tau > c.max_horizon_s) {
    out.status = CatchStatus::never_reaches_height;
    return out;
  }
  // The catching surface: a plane crossing outside the box moves up the path into it.
  if (c.surface_top_m > c.catch_height_m && !inside_box(kf, tau, c)) {
    const double tau_s = surface_time(kf, tau, c);
    if (std::isfinite(tau_s)) {
      h = pz + vz * tau_s - 0.5 * g * tau_s * tau_s;
      tau = tau_s;
      out.raised = true;
    }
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
  out.position(2) = out.raised ? h - c.ball_radius_m : c.catch_height_m;
  if (!capture(c, out)) {
    out.status = CatchStatus::outside_workspace;
    return out;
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
