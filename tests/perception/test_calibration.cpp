// Calibration recovers known mappings from noisy pairs: pixel -> world plane (homography and
// affine), full pinhole (DLT + Gauss-Newton) and two-camera triangulation.
#include "imacatch/perception/calibration.hpp"
#include "imacatch/perception/event_camera_model.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <vector>

namespace ip = imacatch::perception;

namespace {

struct Pairs {
  std::vector<Eigen::Vector2d> px;
  std::vector<Eigen::Vector3d> world;
};

// N pairs of (noisy pixel, noisy robot position) with the ball in the plane x = 0.
Pairs plane_pairs(const ip::PinholeCamera& cam, int n, double px_noise, double m_noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uy(-0.6, 0.6), uz(0.0, 0.9);
  std::normal_distribution<double> np(0.0, px_noise), nm(0.0, m_noise);
  Pairs p;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d w(0.0, uy(rng), uz(rng));
    const Eigen::Vector2d q = cam.project(w);
    p.px.emplace_back(q.x() + np(rng), q.y() + np(rng));
    p.world.emplace_back(w + Eigen::Vector3d(nm(rng), nm(rng), nm(rng)));
  }
  return p;
}

}  // namespace

TEST(Calibration, HomographyRecoversPlaneMappingFrom30NoisyPairs) {
  // Oblique camera: a true perspective mapping of the plane.
  const auto cam = ip::PinholeCamera::looking_at({1.6, 0.5, 0.9}, {0, 0, 0.45}, {0, 0, 1}, 600.0, 640, 480);
  const Pairs p = plane_pairs(cam, 30, 0.3, 0.0005, 1);
  const auto cal = ip::PlaneCalibration::fit(p.px, p.world, ip::PlaneModel::homography);
  std::printf("homography: fit RMS %.5f m, max %.5f m over %d pairs\n", cal.report().rms, cal.report().max, cal.report().pairs);
  EXPECT_LT(cal.report().rms, 0.003);
  // Against the exact mapping on fresh points.
  const Pairs test = plane_pairs(cam, 200, 0.0, 0.0, 2);
  double worst = 0.0;
  for (std::size_t i = 0; i < test.px.size(); ++i)
    worst = std::max(worst, (cal.to_world(test.px[i].x(), test.px[i].y()) - test.world[i]).norm());
  std::printf("homography: worst error on 200 fresh points %.5f m\n", worst);
  EXPECT_LT(worst, 0.004);
  // The affine model cannot represent this perspective: larger error.
  const auto aff = ip::PlaneCalibration::fit(p.px, p.world, ip::PlaneModel::affine);
  std::printf("affine on oblique view: fit RMS %.5f m\n", aff.report().rms);
  EXPECT_GT(aff.report().rms, cal.report().rms);
}

TEST(Calibration, AffineFitsFrontoParallelView) {
  const auto cam = ip::PinholeCamera::looking_at({2.0, 0, 0.45}, {0, 0, 0.45}, {0, 0, 1}, 600.0, 640, 480);
  const Pairs p = plane_pairs(cam, 30, 0.3, 0.0005, 3);
  const auto aff = ip::PlaneCalibration::fit(p.px, p.world, ip::PlaneModel::affine);
  std::printf("affine fronto-parallel: fit RMS %.5f m\n", aff.report().rms);
  EXPECT_LT(aff.report().rms, 0.003);
  EXPECT_NEAR(aff.to_world(cam.cx, cam.cy).z(), 0.45, 0.003);
}

TEST(Calibration, PinholeAndTriangulation) {
  const auto camA = ip::PinholeCamera::looking_at({2.0, 0.3, 0.6}, {0, 0, 0.45}, {0, 0, 1}, 600.0, 640, 480);
  const auto camB = ip::PinholeCamera::looking_at({0.4, -2.0, 0.8}, {0, 0, 0.45}, {0, 0, 1}, 550.0, 640, 480);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-0.4, 0.4), uz(0.1, 0.9);
  std::normal_distribution<double> np(0.0, 0.3);
  std::vector<Eigen::Vector3d> w;
  std::vector<Eigen::Vector2d> pa, pb;
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector3d X(u(rng), u(rng), uz(rng));
    w.push_back(X);
    const Eigen::Vector2d a = camA.project(X), b = camB.project(X);
    pa.emplace_back(a.x() + np(rng), a.y() + np(rng));
    pb.emplace_back(b.x() + np(rng), b.y() + np(rng));
  }
  const auto A = ip::PinholeCalibration::fit(w, pa);
  const auto B = ip::PinholeCalibration::fit(w, pb);
  std::printf("pinhole A: reprojection RMS %.3f px, B: %.3f px\n", A.report().rms, B.report().rms);
  EXPECT_LT(A.report().rms, 0.6);
  EXPECT_LT(B.report().rms, 0.6);
  double worst = 0.0, ss = 0.0;
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d X(u(rng), u(rng), uz(rng));
    const auto t = ip::triangulate(A, camA.project(X), B, camB.project(X));
    worst = std::max(worst, (t.point - X).norm());
    ss += (t.point - X).squaredNorm();
  }
  std::printf("triangulation: RMS %.5f m, worst %.5f m\n", std::sqrt(ss / 50), worst);
  EXPECT_LT(worst, 0.005);
}

TEST(Calibration, RejectsDegenerateInput) {
  std::vector<Eigen::Vector2d> px(3, Eigen::Vector2d(1, 2));
  std::vector<Eigen::Vector3d> w(3, Eigen::Vector3d(0, 0, 0));
  EXPECT_THROW(ip::PlaneCalibration::fit(px, w), std::invalid_argument);
  EXPECT_THROW(ip::PlaneCalibration::fit(px, w, ip::PlaneModel::affine), std::invalid_argument);
}
