#pragma once
// Linear Kalman filter for a flying object with gravity as control input (paper sec:estimator,
// eq:kf-dynamic-model  x_k = F x_{k-1} + G u_k + w_{k-1},  eq:kf-measurement-equation  z_k = H x_k).
//
// N = number of Cartesian axes filtered; the state is [p_a0, pdot_a0, p_a1, pdot_a1, ...] with
// a_j = axes[j] in {0: x, 1: y, 2: z} (world = robot base frame, z up). Per axis
// F = [1 dt; 0 1], G = [dt^2/2; dt] (eq:kf-matrices-1d), u = -g on z and 0 elsewhere, and
// H picks the positions. The 1-D filter is axes {z} (eq:kf-matrices-1d); the paper's 2-D filter
// is axes {z, y}, state [p_z, pdot_z, p_y, pdot_y] (eq:kf-matrices-2d).
// Paper typo: eq:kf-matrices-2d prints F(4,4) = 0, which would zero the y velocity at every
// step, contradicting a constant-velocity horizontal flight and the initial guess pdot_y = 2.5;
// we use 1 (block-diagonal F of two 1-D blocks).
//
// Measurements carry their own time stamps and arrive at their own rate: update(t, z) predicts
// from the filter's time to t with that dt (variable), then corrects. Fixed-size Eigen types;
// update() allocates nothing, throws nothing, logs nothing.
#include "imacatch/estimation/kalman_config.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <array>
#include <cmath>

namespace imacatch::estimation {

enum class MeasurementStatus {
  accepted,
  accepted_reinit,    // accepted after max_consecutive_rejections: covariance re-initialised
  rejected_outlier,   // Mahalanobis gate
  rejected_stale,     // time stamp older than the filter's time
  rejected_invalid,   // NaN / inf in t or z
};

template <int N>
class BallisticKalmanFilter {
  static_assert(N >= 1 && N <= 3, "1 to 3 Cartesian axes");

public:
  static constexpr int kStates = 2 * N;
  using State = Eigen::Matrix<double, kStates, 1>;
  using Covariance = Eigen::Matrix<double, kStates, kStates>;
  using Measurement = Eigen::Matrix<double, N, 1>;
  using MeasCov = Eigen::Matrix<double, N, N>;

  BallisticKalmanFilter(const KalmanConfig& config, const std::array<int, N>& axes, const State& x0)
      : cfg_(config), axes_(axes), x0_(x0) {
    cfg_.validate();
    for (int j = 0; j < N; ++j) {
      if (axes_[j] < 0 || axes_[j] > 2) throw_axes();
      for (int k = 0; k < j; ++k)
        if (axes_[k] == axes_[j]) throw_axes();
    }
    gate_ = cfg_.gate_chi2 > 0.0 ? cfg_.gate_chi2 : chi2_gate_default(N);
    R_ = MeasCov::Identity() * (cfg_.measurement_sigma_m * cfg_.measurement_sigma_m);
    reset();
  }

  // Back to the prior (x0, P0); the next measurement sets the filter's time.
  void reset() noexcept {
    x_ = x0_;
    P_ = prior_covariance();
    t_ = 0.0;
    started_ = false;
    accepted_ = rejected_ = consecutive_rejected_ = reinits_ = outliers_total_ = 0;
    last_d2_ = 0.0;
  }

  // Predict to t (>= time()) and correct with the position measurement z (world axes of axes()).
  MeasurementStatus update(double t, const Measurement& z) noexcept {
    if (!std::isfinite(t) || !z.allFinite()) return reject(MeasurementStatus::rejected_invalid);
    if (started_ && t < t_) return reject(MeasurementStatus::rejected_stale);
    if (started_) {
      predict_in_place(t - t_, x_, P_);
    }
    t_ = t;
    started_ = true;
    Measurement nu;
    for (int j = 0; j < N; ++j) nu(j) = z(j) - x_(2 * j);
    MeasCov S;
    for (int j = 0; j < N; ++j)
      for (int k = 0; k < N; ++k) S(j, k) = P_(2 * j, 2 * k);
    S += R_;
    Eigen::LLT<MeasCov> llt(S);
    last_d2_ = nu.dot(llt.solve(nu));
    MeasurementStatus status = MeasurementStatus::accepted;
    if (cfg_.gating && accepted_ >= cfg_.gate_after && last_d2_ > gate_) {
      if (consecutive_rejected_ + 1 < cfg_.max_consecutive_rejections) {
        return reject(MeasurementStatus::rejected_outlier);
      }
      // Re-acquire: prior covariance around the measurement, velocity kept.
      for (int j = 0; j < N; ++j) x_(2 * j) = z(j);
      P_ = prior_covariance();
      ++reinits_;
      status = MeasurementStatus::accepted_reinit;
      for (int j = 0; j < N; ++j)
        for (int k = 0; k < N; ++k) S(j, k) = P_(2 * j, 2 * k);
      S += R_;
      llt.compute(S);
      nu.setZero();
    }
    // K = P H' S^-1; Joseph form P = (I - K H) P (I - K H)' + K R K'.
    Eigen::Matrix<double, kStates, N> PHt;
    for (int k = 0; k < N; ++k) PHt.col(k) = P_.col(2 * k);
    const Eigen::Matrix<double, kStates, N> K = llt.solve(PHt.transpose()).transpose();
    x_ += K * nu;
    Covariance IKH = Covariance::Identity();
    for (int k = 0; k < N; ++k) IKH.col(2 * k) -= K.col(k);
    P_ = IKH * P_ * IKH.transpose() + K * R_ * K.transpose();
    ++accepted_;
    consecutive_rejected_ = 0;
    return status;
  }

  // The state and covariance predicted to time t (t may be before time(): backwards in time).
  void predict(double t, State& x, Covariance& P) const noexcept {
    x = x_;
    P = P_;
    predict_in_place(t - t_, x, P);
  }
  State predicted_state(double t) const noexcept {
    State x = x_;
    Covariance P = P_;
    predict_in_place(t - t_, x, P);
    return x;
  }

  // eq:kf-dynamic-model over dt: x = F x + G u, P = F P F' + Q (Q only for dt > 0).
  void predict_in_place(double dt, State& x, Covariance& P) const noexcept {
    for (int j = 0; j < N; ++j) {
      const double u = axes_[j] == 2 ? -cfg_.gravity_mps2 : 0.0;
      x(2 * j) += dt * x(2 * j + 1) + 0.5 * dt * dt * u;
      x(2 * j + 1) += dt * u;
    }
    // F P F' with block F: rows then columns.
    for (int j = 0; j < N; ++j) P.row(2 * j) += dt * P.row(2 * j + 1);
    for (int j = 0; j < N; ++j) P.col(2 * j) += dt * P.col(2 * j + 1);
    if (dt > 0.0) {
      const double q = cfg_.accel_noise_psd;
      for (int j = 0; j < N; ++j) {
        P(2 * j, 2 * j) += q * dt * dt * dt / 3.0;
        P(2 * j, 2 * j + 1) += q * dt * dt / 2.0;
        P(2 * j + 1, 2 * j) += q * dt * dt / 2.0;
        P(2 * j + 1, 2 * j + 1) += q * dt;
      }
    }
  }

  Covariance prior_covariance() const noexcept {
    Covariance P0 = Covariance::Zero();
    for (int j = 0; j < N; ++j) {
      P0(2 * j, 2 * j) = cfg_.initial_position_sigma_m * cfg_.initial_position_sigma_m;
      P0(2 * j + 1, 2 * j + 1) = cfg_.initial_velocity_sigma_mps * cfg_.initial_velocity_sigma_mps;
    }
    return P0;
  }

  const State& x() const noexcept { return x_; }
  const Covariance& P() const noexcept { return P_; }
  double time() const noexcept { return t_; }
  bool started() const noexcept { return started_; }
  const std::array<int, N>& axes() const noexcept { return axes_; }
  const KalmanConfig& config() const noexcept { return cfg_; }
  int accepted_count() const noexcept { return accepted_; }
  int rejected_count() const noexcept { return rejected_; }  // outliers + stale + invalid
  int outlier_count() const noexcept { return outliers_total_; }
  int reinit_count() const noexcept { return reinits_; }
  double last_mahalanobis2() const noexcept { return last_d2_; }
  double gate() const noexcept { return gate_; }
  // Index of world axis a (0 x, 1 y, 2 z) in the filter, or -1 when not filtered.
  int index_of_axis(int a) const noexcept {
    for (int j = 0; j < N; ++j)
      if (axes_[j] == a) return j;
    return -1;
  }

private:
  MeasurementStatus reject(MeasurementStatus s) noexcept {
    ++rejected_;
    if (s == MeasurementStatus::rejected_outlier) {
      ++consecutive_rejected_;
      ++outliers_total_;
    }
    return s;
  }
  [[noreturn]] static void throw_axes();

  KalmanConfig cfg_;
  std::array<int, N> axes_;
  State x0_;
  State x_;
  Covariance P_;
  MeasCov R_;
  double gate_ = 0.0;
  double t_ = 0.0;
  bool started_ = false;
  int accepted_ = 0, rejected_ = 0, consecutive_rejected_ = 0, reinits_ = 0, outliers_total_ = 0;
  double last_d2_ = 0.0;
};

using KalmanFilter1D = BallisticKalmanFilter<1>;  // [p_z, pdot_z]
using KalmanFilter2D = BallisticKalmanFilter<2>;  // [p_z, pdot_z, p_y, pdot_y]
using KalmanFilter3D = BallisticKalmanFilter<3>;  // [p_x, pdot_x, p_y, pdot_y, p_z, pdot_z]

// The paper's filters with their initial guesses (sec:estimator).
KalmanFilter1D make_paper_filter_1d(const KalmanConfig& c = {});  // x0 = [0.7, 0]
KalmanFilter2D make_paper_filter_2d(const KalmanConfig& c = {});  // x0 = [0.3, 1, -1.6, 2.5]
KalmanFilter3D make_filter_3d(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                              const KalmanConfig& c = {});

extern template class BallisticKalmanFilter<1>;
extern template class BallisticKalmanFilter<2>;
extern template class BallisticKalmanFilter<3>;

}  // namespace imacatch::estimation
