// Real-time shape: the Kalman update and the catch prediction allocate nothing.
#include "alloc_counter.hpp"
#include "ballistic_truth.hpp"
#include "imacatch/estimation/ballistic_kalman_filter.hpp"
#include "imacatch/estimation/catch_prediction.hpp"

#include <gtest/gtest.h>

namespace imacatch::estimation {
namespace {

TEST(EstimationAllocations, UpdateAndPredictionAllocateNothing) {
  const test::Ballistic b = test::reference_throw();
  test::NoisySensor sensor(1, 0.002);
  KalmanFilter1D kf1 = make_paper_filter_1d();
  KalmanFilter2D kf2 = make_paper_filter_2d();
  KalmanFilter3D kf3 = make_filter_3d(b.p0, b.v0);
  const CatchPredictor pred;
  double sink = 0.0;
  imacatch::test::AllocationScope scope;
  for (int k = 0; k < 300; ++k) {
    const double t = k / 500.0;
    Eigen::Vector3d p = sensor.measure(b, t);
    if (k == 200) p.y() += 0.5;
    kf1.update(t, KalmanFilter1D::Measurement(p.z()));
    kf2.update(t, KalmanFilter2D::Measurement(p.z(), p.y()));
    kf3.update(t, KalmanFilter3D::Measurement(p));
    sink += pred.predict(kf1, t).t_c + pred.predict(kf2, t).t_c + pred.predict(kf3, t).t_c;
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(kf2.outlier_count(), 1);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace imacatch::estimation
