// Kalman filter with gravity input (sec:estimator) on simulated ballistic flights: 2 mm noise,
// 500 Hz, several seeds; variable measurement intervals; outlier gating; catch prediction.
#include "ballistic_truth.hpp"
#include "imacatch/estimation/ballistic_kalman_filter.hpp"
#include "imacatch/estimation/catch_prediction.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>

namespace imacatch::estimation {
namespace {

using test::Ballistic;
using test::NoisySensor;

constexpr double kSigma = 0.002;
constexpr double kRate = 500.0;
constexpr double kCatchBall = 0.35 + 0.031;  // ball centre at the catch

template <int N>
typename BallisticKalmanFilter<N>::Measurement pick(const BallisticKalmanFilter<N>& kf,
                                                     const Eigen::Vector3d& p) {
  typename BallisticKalmanFilter<N>::Measurement z;
  for (int j = 0; j < N; ++j) z(j) = p(kf.axes()[j]);
  return z;
}

struct Errors {
  double pos = 0.0, vel = 0.0, tc_at_100ms_before = 0.0;
  void max_with(const Errors& o) {
    pos = std::max(pos, o.pos);
    vel = std::max(vel, o.vel);
    tc_at_100ms_before = std::max(tc_at_100ms_before, o.tc_at_100ms_before);
  }
  void print(const char* what) const {
    std::printf("[ figures  ] %s: worst over seeds: |p err| %.2f mm, |v err| %.4f m/s after 100 ms; "
                "|t_c err| %.2f ms at 100 ms before the catch\n",
                what, 1e3 * pos, vel, 1e3 * tc_at_100ms_before);
  }
};

// Runs a flight from b.t0 until t_end; measurement times from jitter (0 = regular 500 Hz).
template <int N>
Errors run_flight(BallisticKalmanFilter<N>& kf, const Ballistic& b, unsigned seed, double jitter) {
  NoisySensor sensor(seed, kSigma);
  std::uniform_real_distribution<double> U(-jitter, jitter);
  const double tc = b.crossing_time(kCatchBall);
  const CatchConfig cc;
  Errors e;
  bool at100 = false, at_tc = false;
  for (int k = 0;; ++k) {
    const double t = b.t0 + k / kRate + (k > 0 ? U(sensor.rng) : 0.0);
    if (t > tc) break;
    EXPECT_NE(kf.update(t, pick(kf, sensor.measure(b, t))), MeasurementStatus::rejected_outlier)
        << "k=" << k;
    if (!at100 && t >= b.t0 + 0.1) {
      at100 = true;
      for (int j = 0; j < N; ++j) {
        const int a = kf.axes()[j];
        e.pos = std::max(e.pos, std::abs(kf.x()(2 * j) - b.position(t)(a)));
        e.vel = std::max(e.vel, std::abs(kf.x()(2 * j + 1) - b.velocity(t)(a)));
      }
    }
    if (!at_tc && t >= tc - 0.1) {
      at_tc = true;
      const CatchPrediction cp = predict_catch(kf, t, cc);
      EXPECT_EQ(cp.status, CatchStatus::ok);
      e.tc_at_100ms_before = std::abs(cp.t_c - tc);
    }
  }
  EXPECT_TRUE(at100 && at_tc);
  return e;
}

TEST(KalmanFilter, Drop1DConvergesOnSeveralSeeds) {
  Errors worst;
  for (unsigned seed = 1; seed <= 8; ++seed) {
    KalmanFilter1D kf = make_paper_filter_1d();
    const Errors e = run_flight(kf, test::reference_drop(), seed, 0.0);
    EXPECT_LT(e.pos, 0.005) << "seed " << seed;
    EXPECT_LT(e.vel, 0.05) << "seed " << seed;
    EXPECT_LT(e.tc_at_100ms_before, 0.005) << "seed " << seed;
    worst.max_with(e);
  }
  worst.print("Drop1DConvergesOnSeveralSeeds");
}

TEST(KalmanFilter, Throw2DPaperStateWithVariableIntervals) {
  Errors worst;
  for (unsigned seed = 11; seed <= 18; ++seed) {
    KalmanFilter2D kf = make_paper_filter_2d();  // [p_z, pdot_z, p_y, pdot_y] = [0.3, 1, -1.6, 2.5]
    const Errors e = run_flight(kf, test::reference_throw(), seed, 0.8e-3);
    EXPECT_LT(e.pos, 0.005) << "seed " << seed;
    EXPECT_LT(e.vel, 0.05) << "seed " << seed;
    EXPECT_LT(e.tc_at_100ms_before, 0.005) << "seed " << seed;
    worst.max_with(e);
  }
  worst.print("Throw2DPaperStateWithVariableIntervals");
}

TEST(KalmanFilter, Throw3D) {
  Errors worst;
  Ballistic b = test::reference_throw();
  b.v0.x() = 0.3;
  b.p0.x() = 0.35;
  for (unsigned seed = 21; seed <= 25; ++seed) {
    KalmanFilter3D kf = make_filter_3d(Eigen::Vector3d(0.4, -1.4, 0.5), Eigen::Vector3d(0, 2, 2));
    const Errors e = run_flight(kf, b, seed, 0.5e-3);
    EXPECT_LT(e.pos, 0.005) << "seed " << seed;
    EXPECT_LT(e.vel, 0.05) << "seed " << seed;
    EXPECT_LT(e.tc_at_100ms_before, 0.005) << "seed " << seed;
    worst.max_with(e);
  }
  worst.print("Throw3D");
}

TEST(KalmanFilter, IrregularRateSparseMeasurements) {
  // 100-400 Hz random intervals: predict with the measurement's own dt.
  const Ballistic b = test::reference_drop();
  KalmanFilter1D kf = make_paper_filter_1d();
  NoisySensor sensor(77, kSigma);
  std::uniform_real_distribution<double> gap(1.0 / 400.0, 1.0 / 100.0);
  double t = 0.0;
  while (t < 0.2) {
    kf.update(t, KalmanFilter1D::Measurement(sensor.measure(b, t).z()));
    t += gap(sensor.rng);
  }
  const double tk = kf.time();
  EXPECT_NEAR(kf.x()(0), b.position(tk).z(), 0.004);
  EXPECT_NEAR(kf.x()(1), b.velocity(tk).z(), 0.06);
  // Prediction ahead in time follows the ballistic truth.
  EXPECT_NEAR(kf.predicted_state(tk + 0.05)(0), b.position(tk + 0.05).z(), 0.006);
}

TEST(KalmanFilter, OutlierOfHalfAMetreIsRejectedAndCounted) {
  for (unsigned seed = 31; seed <= 34; ++seed) {
    const Ballistic b = test::reference_throw();
    KalmanFilter2D kf = make_paper_filter_2d();
    NoisySensor sensor(seed, kSigma);
    int outliers = 0;
    for (int k = 0; k < 150; ++k) {
      const double t = k / kRate;
      Eigen::Vector3d p = sensor.measure(b, t);
      const bool inject = k == 60 || k == 100;
      if (inject) p.y() += 0.5;  // 0.5 m off along y (and a z one at k = 100)
      if (k == 100) p.z() -= 0.5;
      const MeasurementStatus s = kf.update(t, pick(kf, p));
      if (inject) {
        EXPECT_EQ(s, MeasurementStatus::rejected_outlier) << "seed " << seed << " k " << k;
        EXPECT_GT(kf.last_mahalanobis2(), kf.gate());
        ++outliers;
      } else {
        EXPECT_EQ(s, MeasurementStatus::accepted) << "seed " << seed << " k " << k;
      }
    }
    EXPECT_EQ(kf.outlier_count(), outliers);
    EXPECT_EQ(kf.rejected_count(), outliers);
    EXPECT_EQ(kf.accepted_count(), 150 - outliers);
    const double t = kf.time();
    EXPECT_NEAR(kf.x()(0), b.position(t).z(), 0.005);
    EXPECT_NEAR(kf.x()(2), b.position(t).y(), 0.005);
  }
}

TEST(KalmanFilter, ReacquiresAfterPersistentJump) {
  // The track jumps 0.3 m for good (e.g. re-detection of the ball): after
  // max_consecutive_rejections the filter re-initialises around the new data.
  KalmanConfig c;
  c.max_consecutive_rejections = 10;
  KalmanFilter1D kf = make_paper_filter_1d(c);
  const Ballistic b = test::reference_drop();
  NoisySensor sensor(5, kSigma);
  int reinit = 0;
  for (int k = 0; k < 100; ++k) {
    const double t = k / kRate;
    const double z = sensor.measure(b, t).z() + (k >= 50 ? 0.3 : 0.0);
    if (kf.update(t, KalmanFilter1D::Measurement(z)) == MeasurementStatus::accepted_reinit) ++reinit;
  }
  EXPECT_EQ(reinit, 1);
  EXPECT_EQ(kf.outlier_count(), 9);
  EXPECT_NEAR(kf.x()(0), b.position(kf.time()).z() + 0.3, 0.01);
}

TEST(KalmanFilter, StaleAndInvalidMeasurementsRejected) {
  KalmanFilter1D kf = make_paper_filter_1d();
  EXPECT_EQ(kf.update(0.01, KalmanFilter1D::Measurement(0.67)), MeasurementStatus::accepted);
  EXPECT_EQ(kf.update(0.005, KalmanFilter1D::Measurement(0.67)), MeasurementStatus::rejected_stale);
  EXPECT_EQ(kf.update(NAN, KalmanFilter1D::Measurement(0.67)), MeasurementStatus::rejected_invalid);
  EXPECT_EQ(kf.update(0.02, KalmanFilter1D::Measurement(NAN)), MeasurementStatus::rejected_invalid);
  EXPECT_EQ(kf.rejected_count(), 3);
  EXPECT_EQ(kf.outlier_count(), 0);
  EXPECT_DOUBLE_EQ(kf.time(), 0.01);
}

TEST(KalmanFilter, NoiseFreePredictionIsExactBallistics) {
  // Q = 0: predicting the prior is exactly F x + G u (eq:kf-dynamic-model, F(4,4) = 1).
  KalmanConfig c;
  c.accel_noise_psd = 0.0;
  KalmanFilter2D kf(c, {2, 1}, KalmanFilter2D::State(0.3, 1.0, -1.6, 2.5));
  kf.update(0.0, KalmanFilter2D::Measurement(0.3, -1.6));
  const KalmanFilter2D::State x = kf.predicted_state(0.4);
  const Ballistic b{Eigen::Vector3d(0.0, kf.x()(2), kf.x()(0)), Eigen::Vector3d(0.0, kf.x()(3), kf.x()(1))};
  EXPECT_NEAR(x(0), b.position(0.4).z(), 1e-12);
  EXPECT_NEAR(x(1), b.velocity(0.4).z(), 1e-12);
  EXPECT_NEAR(x(2), b.position(0.4).y(), 1e-12);
  EXPECT_NEAR(x(3), 2.5 + (kf.x()(3) - 2.5), 1e-12);  // y velocity kept (not zeroed)
}

TEST(KalmanFilter, ConfigValidationNamesTheField) {
  KalmanConfig c;
  c.measurement_sigma_m = 0.0;
  try {
    make_paper_filter_1d(c);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("KalmanConfig.measurement_sigma_m"), std::string::npos);
  }
  EXPECT_THROW(KalmanFilter2D(KalmanConfig{}, {2, 2}, KalmanFilter2D::State::Zero()),
               std::invalid_argument);
  CatchConfig cc;
  cc.max_sigma_t_s = -1;
  try {
    CatchPredictor p(cc);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("CatchConfig.max_sigma_t_s"), std::string::npos);
  }
}

TEST(CatchPrediction, StatusesNotConvergedNeverAndOutside) {
  CatchPredictor pred;
  KalmanFilter1D kf = make_paper_filter_1d();
  EXPECT_EQ(pred.predict(kf, 0.0).status, CatchStatus::no_estimate);
  const Ballistic b = test::reference_drop();
  NoisySensor sensor(3, kSigma);
  kf.update(0.0, KalmanFilter1D::Measurement(sensor.measure(b, 0.0).z()));
  EXPECT_EQ(pred.predict(kf, 0.0).status, CatchStatus::not_converged);  // 1 measurement
  for (int k = 1; k < 30; ++k)
    kf.update(k / kRate, KalmanFilter1D::Measurement(sensor.measure(b, k / kRate).z()));
  EXPECT_EQ(pred.predict(kf, kf.time()).status, CatchStatus::ok);
  // Below the plane and falling: never (already past).
  {
    KalmanConfig c;
    KalmanFilter1D low(c, {2}, KalmanFilter1D::State(0.2, -1.0));
    for (int k = 0; k < 20; ++k) low.update(k * 0.002, KalmanFilter1D::Measurement(0.2 - k * 0.002));
    EXPECT_EQ(pred.predict(low, low.time()).status, CatchStatus::never_reaches_height);
  }
  // A throw whose apex stays below the plane: never.
  {
    Ballistic lob{Eigen::Vector3d(0.45, -0.5, 0.1), Eigen::Vector3d(0.0, 1.0, 1.0)};
    KalmanFilter2D kf2 = make_paper_filter_2d();
    NoisySensor s2(4, kSigma);
    for (int k = 0; k < 40; ++k) {
      const Eigen::Vector3d p = s2.measure(lob, k / kRate);
      kf2.update(k / kRate, KalmanFilter2D::Measurement(p.z(), p.y()));
    }
    EXPECT_EQ(pred.predict(kf2, kf2.time()).status, CatchStatus::never_reaches_height);
  }
  // A throw that crosses the plane far beyond the workspace in y: outside.
  {
    Ballistic far{Eigen::Vector3d(0.45, -1.5, 0.45), Eigen::Vector3d(0.0, 5.0, 2.9)};
    KalmanFilter2D kf2 = make_paper_filter_2d();
    NoisySensor s2(5, kSigma);
    for (int k = 0; k < 60; ++k) {
      const Eigen::Vector3d p = s2.measure(far, k / kRate);
      kf2.update(k / kRate, KalmanFilter2D::Measurement(p.z(), p.y()));
    }
    const CatchPrediction cp = pred.predict(kf2, kf2.time());
    EXPECT_EQ(cp.status, CatchStatus::outside_workspace);
    EXPECT_GT(cp.position.y(), 0.7);
  }
}

TEST(CatchPrediction, StateAtTheCatchMatchesBallistics) {
  const Ballistic b = test::reference_throw();
  KalmanFilter2D kf = make_paper_filter_2d();
  NoisySensor sensor(9, kSigma);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d p = sensor.measure(b, k / kRate);
    kf.update(k / kRate, KalmanFilter2D::Measurement(p.z(), p.y()));
  }
  const CatchPrediction cp = predict_catch(kf, kf.time(), CatchConfig{});
  ASSERT_EQ(cp.status, CatchStatus::ok);
  const double tc = b.crossing_time(kCatchBall);
  EXPECT_NEAR(cp.t_c, tc, 0.003);
  EXPECT_NEAR(cp.time_to_catch, tc - kf.time(), 0.003);
  EXPECT_NEAR(cp.position.z(), 0.35, 1e-12);
  EXPECT_NEAR(cp.ball_position.z(), kCatchBall, 1e-12);
  EXPECT_NEAR(cp.position.y(), b.position(tc).y(), 0.005);
  EXPECT_NEAR(cp.position.x(), 0.45, 1e-12);  // unobserved axis
  EXPECT_NEAR(cp.velocity.z(), b.velocity(tc).z(), 0.03);
  EXPECT_NEAR(cp.velocity.y(), b.velocity(tc).y(), 0.03);
  EXPECT_NEAR(cp.covariance(2, 2), 0.0, 1e-15);  // the plane fixes z
  EXPECT_GT(cp.covariance(1, 1), 0.0);
}

struct Spread {
  double emp_tc, emp_v, pred_tc, pred_v;
};
Spread spread_over_seeds(const KalmanConfig& c, int runs) {
  const Ballistic b = test::reference_drop();
  const double tc = b.crossing_time(kCatchBall);
  double s2_tc = 0.0, s2_v = 0.0, pred_tc = 0.0, pred_v = 0.0;
  for (int r = 0; r < runs; ++r) {
    KalmanFilter1D kf = make_paper_filter_1d(c);
    NoisySensor sensor(1000 + r, kSigma);
    for (int k = 0; k <= 50; ++k)
      kf.update(k / kRate, KalmanFilter1D::Measurement(sensor.measure(b, k / kRate).z()));
    const CatchPrediction cp = predict_catch(kf, kf.time(), CatchConfig{});
    s2_tc += (cp.t_c - tc) * (cp.t_c - tc);
    s2_v += (cp.velocity.z() - b.velocity(tc).z()) * (cp.velocity.z() - b.velocity(tc).z());
    pred_tc += cp.sigma_t_c * cp.sigma_t_c;
    pred_v += cp.covariance(5, 5);
  }
  return {std::sqrt(s2_tc / runs), std::sqrt(s2_v / runs), std::sqrt(pred_tc / runs),
          std::sqrt(pred_v / runs)};
}

TEST(CatchPrediction, PropagatedSigmaMatchesTheSpreadOverSeeds) {
  // 100 ms into the drop, over 400 seeds. With Q = 0 the filter's model is the truth's, so the
  // propagated sigma(t_c) and sigma(v_z(t_c)) must match the empirical spread (+-20 %).
  KalmanConfig exact;
  exact.accel_noise_psd = 0.0;
  const Spread s = spread_over_seeds(exact, 400);
  EXPECT_NEAR(s.pred_tc / s.emp_tc, 1.0, 0.2);
  EXPECT_NEAR(s.pred_v / s.emp_v, 1.0, 0.2);
  // With the default Q (unmodelled drag etc.) the prediction is conservative.
  const Spread d = spread_over_seeds(KalmanConfig{}, 400);
  EXPECT_GT(d.pred_tc, 0.9 * d.emp_tc);
  EXPECT_GT(d.pred_v, 0.9 * d.emp_v);
}

}  // namespace
}  // namespace imacatch::estimation
