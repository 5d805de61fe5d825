// Two-camera fusion (issue 18) against the true ballistic path: cameras at their own instants,
// pixel noise, pinhole calibrations fitted from noisy point pairs; one camera alone gives no
// point; near-parallel rays and mismatched detections are rejected.
#include "imacatch/perception/stereo_fusion.hpp"
#include "imacatch/perception/event_camera_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace ip = imacatch::perception;

namespace {

Eigen::Vector3d ball_at(double t) {  // a throw: 2.5 m/s along y, 0.4 m/s along x, 2.8 m/s up
  return Eigen::Vector3d(0.45 + 0.4 * t, -1.2 + 2.5 * t, 0.5 + 2.8 * t - 0.5 * 9.81 * t * t);
}

// The camera's exact 3x4 projection K [R | t].
ip::PinholeCalibration exact(const ip::PinholeCamera& c) {
  Eigen::Matrix3d K;
  K << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1;
  Eigen::Matrix<double, 3, 4> Rt;
  Rt.leftCols<3>() = c.world_to_camera.linear();
  Rt.col(3) = c.world_to_camera.translation();
  return ip::PinholeCalibration(K * Rt);
}

// A fit from n noisy pairs spread through a box (the calibration target moved by the robot).
ip::PinholeCalibration fitted(const ip::PinholeCamera& c, int n, double noise_px, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(0.2, 0.8), uy(-1.2, 0.2), uz(0.3, 1.0);
  std::normal_distribution<double> np(0.0, noise_px);
  std::vector<Eigen::Vector3d> w;
  std::vector<Eigen::Vector2d> px;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p(ux(rng), uy(rng), uz(rng));
    const Eigen::Vector2d q = c.project(p);
    w.push_back(p);
    px.emplace_back(q.x() + np(rng), q.y() + np(rng));
  }
  return ip::PinholeCalibration::fit(w, px);
}

const ip::PinholeCamera kA = ip::PinholeCamera::looking_at({2.2, -0.6, 0.8}, {0.5, -0.5, 0.6}, {0, 0, 1}, 600, 640, 480);
const ip::PinholeCamera kB = ip::PinholeCamera::looking_at({0.8, 1.4, 0.9}, {0.5, -0.5, 0.6}, {0, 0, 1}, 600, 640, 480);

struct FusionRun {
  std::vector<ip::StereoPoint> points;
  ip::StereoCounts counts;
};

// Camera a every period_a, camera b every period_b (offset), both with pixel noise; only the
// cameras in `use` report.
FusionRun run(const ip::PinholeCalibration& ca, const ip::PinholeCalibration& cb, const ip::PinholeCamera& A,
        const ip::PinholeCamera& B, double noise_px, bool use_b = true) {
  ip::StereoFusion f(ca, cb);
  std::mt19937 rng(7);
  std::normal_distribution<double> np(0.0, noise_px);
  FusionRun r;
  const std::int64_t pa = 1000, pb = 1130;  // us
  std::int64_t ta = 0, tb = 310;
  while (ta < 400000 || tb < 400000) {
    const bool a_next = ta <= tb;
    const std::int64_t t = a_next ? ta : tb;
    const Eigen::Vector2d q = (a_next ? A : B).project(ball_at(1e-6 * t));
    const ip::PixelSample d{t, q.x() + np(rng), q.y() + np(rng)};
    ip::StereoPoint out;
    if (a_next) ta += pa; else tb += pb;
    if (!a_next && !use_b) continue;
    if (f.push(a_next ? 0 : 1, d, out)) r.points.push_back(out);
  }
  r.counts = f.counts();
  return r;
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

TEST(StereoFusion, CameraCentreIsTheProjectionsNullSpace) {
  const Eigen::Vector3d c = ip::camera_centre(exact(kA).matrix());
  EXPECT_NEAR((c - Eigen::Vector3d(2.2, -0.6, 0.8)).norm(), 0.0, 1e-9);
}

TEST(StereoFusion, ExactCamerasRecoverThePathAtTheOtherCamerasInstants) {
  const FusionRun r = run(exact(kA), exact(kB), kA, kB, 0.0);
  ASSERT_GT(r.points.size(), 300u);
  double worst = 0.0;
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    const auto& p = r.points[i];
    worst = std::max(worst, (p.p - ball_at(1e-6 * p.t_us)).norm());
    if (i > 0) {
      EXPECT_LT(r.points[i - 1].t_us, p.t_us);
    }
  }
  // Only the interpolation over <= 1.13 ms is approximate: the image motion is not linear in
  // time (perspective and gravity), 2nd order: a * dt^2 / 8 ~ 10 m/s^2 * (1.1 ms)^2 / 8 ~ 2 um.
  EXPECT_LT(worst, 2e-5);
  EXPECT_EQ(r.counts.rejected, 0u);
}

TEST(StereoFusion, NoisyPixelsAndFittedCalibrationsGiveMillimetres) {
  const FusionRun r = run(fitted(kA, 30, 0.5, 1), fitted(kB, 30, 0.5, 2), kA, kB, 0.5);
  ASSERT_GT(r.points.size(), 300u);
  std::vector<double> e;
  for (const auto& p : r.points) e.push_back((p.p - ball_at(1e-6 * p.t_us)).norm());
  // 0.5 px at 600 px focal length and ~1.8 m range: ~1.5 mm per ray, a few mm fused with the
  // calibration's own error.
  EXPECT_LT(median(e), 3e-3);
}

TEST(StereoFusion, OneCameraAloneGivesNoPoint) {
  const FusionRun r = run(exact(kA), exact(kB), kA, kB, 0.0, /*use_b=*/false);
  EXPECT_TRUE(r.points.empty());
  EXPECT_EQ(r.counts.fused, 0u);
  EXPECT_GT(r.counts.monocular, 390u);  // every detection of camera a
}

TEST(StereoFusion, NearParallelRaysAreRejected) {
  // Two cameras 2 cm apart at ~1.8 m: rays meet at ~0.6 degrees.
  const auto B = ip::PinholeCamera::looking_at({2.2, -0.58, 0.8}, {0.5, -0.5, 0.6}, {0, 0, 1}, 600, 640, 480);
  const FusionRun r = run(exact(kA), exact(B), kA, B, 0.0);
  EXPECT_TRUE(r.points.empty());
  EXPECT_GT(r.counts.rejected, 300u);
}

TEST(StereoFusion, DetectionsOfDifferentObjectsAreRejected) {
  // Camera b reports a point 10 cm off the ball's (another blob): the rays miss each other.
  ip::StereoFusion f(exact(kA), exact(kB));
  ip::StereoPoint out;
  int fused = 0;
  for (std::int64_t t = 0; t < 50000; t += 1000) {
    const Eigen::Vector2d a = kA.project(ball_at(1e-6 * t));
    const Eigen::Vector2d b = kB.project(ball_at(1e-6 * (t + 500)) + Eigen::Vector3d(0, 0, 0.1));
    fused += f.push(0, {t, a.x(), a.y()}, out);
    fused += f.push(1, {t + 500, b.x(), b.y()}, out);
  }
  EXPECT_EQ(fused, 0);
  EXPECT_GT(f.counts().rejected, 90u);
}

TEST(StereoFusion, BadSettingsNameTheField) {
  ip::StereoSettings s;
  s.max_gap_s = 0.0;
  try {
    ip::StereoFusion f(exact(kA), exact(kB), s);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_gap_s"), std::string::npos);
  }
  EXPECT_THROW(ip::StereoFusion(exact(kA), exact(kA)), std::invalid_argument);
}
