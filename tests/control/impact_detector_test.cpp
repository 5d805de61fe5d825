// Impact detector: tare, inertia compensation and the F_th trigger on synthetic sensor signals
// built from the sensor model F_s = m_b a - m_b g_vec - F_obj (independent of the detector).
#include "imacatch/control/impact_detector.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "alloc_counter.hpp"

namespace {

using imacatch::control::ImpactDetector;
using imacatch::control::ImpactDetectorConfig;
using Eigen::Vector3d;

constexpr double kMass = 0.42415, kG = 9.81, kDt = 0.001;
const Vector3d kBias(0.31, -0.12, 0.05);  // sensor offset, removed by the tare

// Basket moving vertically: z(t) = A sin(w t) -> v = A w cos, a = -A w^2 sin.
struct Motion {
  double A = 0.02, w = 2 * M_PI * 2.75;  // peak acceleration A w^2 = 5.97 m/s^2 (the planner's 6)
  Vector3d v(double t) const { return Vector3d(0, 0, A * w * std::cos(w * t)); }
  Vector3d a(double t) const { return Vector3d(0, 0, -A * w * w * std::sin(w * t)); }
};

Vector3d sensor(const Vector3d& a, const Vector3d& F_obj) {
  return kMass * a - kMass * Vector3d(0, 0, -kG) - F_obj + kBias;
}

TEST(ImpactDetector, CompensatesWeightAndInertiaOfTheBasket) {
  const Motion mo;
  ImpactDetectorConfig c;
  ImpactDetector with(c);
  c.compensate_inertia = false;
  ImpactDetector without(c);
  for (int k = 0; k < 100; ++k) {  // still: tare
    with.tare(sensor(Vector3d::Zero(), Vector3d::Zero()));
    without.tare(sensor(Vector3d::Zero(), Vector3d::Zero()));
  }
  EXPECT_NEAR((with.tare_force() - (Vector3d(0, 0, kMass * kG) + kBias)).norm(), 0.0, 1e-12);
  double worst_with = 0.0, worst_without = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * kDt;
    const Vector3d F = sensor(mo.a(t), Vector3d::Zero());
    EXPECT_FALSE(with.update(t, F, mo.v(t)));
    without.update(t, F, mo.v(t));
    if (k > 50) {  // after the filter's start-up
      worst_with = std::max(worst_with, with.external_force().norm());
      worst_without = std::max(worst_without, without.external_force().norm());
    }
  }
  // Uncompensated: the inertia m_b a itself (2.53 N peak). Compensated: the low-pass lag only,
  // |m_b a| * w / (2 pi f_c) ~ 2.53 * 17.3 / 628 = 0.07 N, plus the half-sample difference offset.
  EXPECT_NEAR(worst_without, kMass * mo.A * mo.w * mo.w, 0.01);
  EXPECT_LT(worst_with, 0.15);
  EXPECT_FALSE(with.fired());
}

TEST(ImpactDetector, FiresOnTheFirstSampleAboveTheThreshold) {
  ImpactDetector d;
  for (int k = 0; k < 10; ++k) d.tare(sensor(Vector3d::Zero(), Vector3d::Zero()));
  // The object pushes down with a ramp of 1 N per ms from t = 0.05 s: |F| = 1, 2, 3, 4 N ...
  // 3 N is not > 3 N; the 4 N sample at t = 0.053 s fires.
  int fired_at = -1;
  {
    imacatch::test::AllocationScope scope;
    for (int k = 0; k < 100; ++k) {
      const double t = k * kDt;
      const double f = k >= 50 ? (k - 49) * 1.0 : 0.0;
      if (d.update(t, sensor(Vector3d::Zero(), Vector3d(0, 0, -f)), Vector3d::Zero())) fired_at = k;
    }
    EXPECT_EQ(scope.count(), 0u);
  }
  EXPECT_EQ(fired_at, 53);
  EXPECT_TRUE(d.fired_by_force());
  EXPECT_NEAR(d.t_impact(), 0.053, 1e-12);
  EXPECT_NEAR(d.external_force().z(), 50.0, 1e-9);  // the object's push, sign of the log (+ down load)
  // Non-finite samples are ignored, never fire.
  ImpactDetector e;
  EXPECT_FALSE(e.update(0.0, Vector3d::Constant(std::nan("")), Vector3d::Zero()));
  EXPECT_FALSE(e.fired());
  e.force_trigger(0.4);
  EXPECT_TRUE(e.fired());
  EXPECT_FALSE(e.fired_by_force());
  EXPECT_THROW(ImpactDetector(ImpactDetectorConfig{0.0}), std::invalid_argument);
}

}  // namespace
