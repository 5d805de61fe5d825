// PUCK on simulated recordings (event-camera model): falling ball, throw, sparse bouncing ball.
#include "sim_scenarios.hpp"

#include <gtest/gtest.h>

#include <cstdio>

namespace ip = imacatch::perception;
namespace sim = imacatch::perception::sim;

namespace {

void print(const char* tag, const sim::Scenario& s, const sim::RunResult& r) {
  std::printf("[%s %s] events/s %.0f ticks %zu first fix %.1f ms RMS %.2f px within10 %.3f RMS %.4f m (calib %.4f m) lag %.2f ms latency(median) %.1f us\n",
              s.name, tag, r.events_per_s, r.outputs.size(), r.first_fix_ms, r.rms_px, r.within10, r.rms_m,
              r.calib_rms_m, r.lag_ms, r.median_latency_us);
}

}  // namespace

TEST(PuckTracking, FallingBall) {
  const auto s = sim::drop();
  const auto r = sim::run(s);
  print("fixed", s, r);
  // Released at rest: the ball moves < 2 px in its first 30 ms, so the first fix comes later.
  EXPECT_GE(r.first_fix_ms, 0.0);
  EXPECT_LT(r.first_fix_ms, 70.0);
  EXPECT_LT(r.rms_px, 1.5);
  EXPECT_GT(r.within10, 0.96);
  EXPECT_LT(r.lag_ms, 1.0);
  EXPECT_LT(r.rms_m, 0.01);
}

TEST(PuckTracking, FallingBallInHeavyNoise) {
  // 5 Hz background activity per pixel (the top of the v2e range): 1.5 Mev/s of noise.
  auto s = sim::drop();
  s.events.noise_rate_hz = 5.0;
  const auto r = sim::run(s);
  print("noise5Hz", s, r);
  EXPECT_LT(r.first_fix_ms, 70.0);
  EXPECT_LT(r.rms_px, 1.5);
  EXPECT_GT(r.within10, 0.95);
}

TEST(PuckTracking, Throw) {
  const auto s = sim::throw_yz();
  const auto r = sim::run(s);
  print("fixed", s, r);
  EXPECT_LT(r.first_fix_ms, 20.0);
  EXPECT_LT(r.rms_px, 1.5);
  EXPECT_GT(r.within10, 0.98);
  EXPECT_LT(r.rms_m, 0.01);
  EXPECT_LT(r.lag_ms, 1.0);
}

TEST(PuckTracking, SparseBouncingBall) {
  const auto s = sim::sparse_bounce();
  ip::PuckSettings p;
  const auto r = sim::run(s, p);
  print("fixed", s, r);
  EXPECT_GT(r.events_per_s, 800.0);
  EXPECT_LT(r.events_per_s, 5000.0);
  EXPECT_LT(r.rms_px, 4.0);
  EXPECT_GT(r.within10, 0.97);
  EXPECT_LT(r.rms_m, 0.025);
  EXPECT_LT(r.lag_ms, 3.0);
  // The original PUCK (raw EROS, no prediction) for comparison.
  ip::PuckSettings orig;
  orig.recency = false;
  orig.motion_prediction = false;
  orig.lost_confidence = 0.0;
  const auto o = sim::run(s, orig);
  print("original", s, o);
  EXPECT_LT(o.within10, r.within10);  // the trail failure of the original, fixed
}

TEST(PuckTracking, DenseBouncingBall) {
  const auto s = sim::dense_bounce();
  const auto r = sim::run(s);
  print("fixed", s, r);
  EXPECT_GT(r.events_per_s, 20000.0);
  EXPECT_LT(r.rms_px, 1.5);
  EXPECT_GT(r.within10, 0.98);
  EXPECT_LT(r.lag_ms, 1.0);
  ip::PuckSettings orig;
  orig.recency = false;
  orig.motion_prediction = false;
  orig.lost_confidence = 0.0;
  print("original", s, sim::run(s, orig));
}

TEST(PuckTracking, FastSparseBouncingBall) {
  const auto s = sim::fast_sparse_bounce();
  const auto r = sim::run(s);
  print("fixed", s, r);
  EXPECT_LT(r.events_per_s, 5000.0);
  EXPECT_LT(r.rms_px, 5.0);
  EXPECT_GT(r.within10, 0.93);
}

TEST(PuckTracking, ReDetectsAfterLoss) {
  // The ball jumps 0.3 m sideways at t = 0.2 s (as after an occlusion): the track is lost and
  // the ball found again by detection.
  auto s = sim::throw_yz();
  s.name = "jump";
  const auto base = s.ball;
  s.ball = [base](double t) {
    Eigen::Vector3d p = base(t);
    if (t >= 0.2) {
      p.y() -= 0.3;
      p.z() += 0.12;
    }
    return p;
  };
  const auto r = sim::run(s);
  print("fixed", s, r);
  std::size_t n = 0, ok = 0;
  double reacquired = -1.0;
  for (const auto& o : r.outputs) {
    const double t = o.estimate.t_us * 1e-6;
    if (t < 0.2) continue;
    const bool near = o.estimate.valid() &&
                      (Eigen::Vector2d(o.estimate.u, o.estimate.v) - sim::truth_px(s, t)).norm() < 10.0;
    if (near && reacquired < 0) reacquired = (t - 0.2) * 1e3;
    if (t > 0.26) ++n, ok += near;
  }
  std::printf("[jump] re-acquired after %.1f ms, within10 after 60 ms: %.3f\n", reacquired, n ? double(ok) / n : 0.0);
  EXPECT_GE(reacquired, 0.0);
  EXPECT_LT(reacquired, 60.0);
  EXPECT_GT(static_cast<double>(ok) / static_cast<double>(n), 0.95);
}

TEST(PuckTracking, ThreadedEqualsSingleThread) {
  auto s = sim::drop();
  s.duration_s = 0.12;
  const auto a = sim::run(s, {}, false);
  const auto b = sim::run(s, {}, true);
  ASSERT_EQ(a.outputs.size(), b.outputs.size());
  for (std::size_t i = 0; i < a.outputs.size(); ++i) {
    EXPECT_EQ(a.outputs[i].estimate.t_us, b.outputs[i].estimate.t_us);
    EXPECT_EQ(a.outputs[i].estimate.u, b.outputs[i].estimate.u);
    EXPECT_EQ(a.outputs[i].estimate.v, b.outputs[i].estimate.v);
  }
}
