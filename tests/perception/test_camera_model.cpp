// Event-camera model: sub-millisecond timestamps, polarity at the leading / trailing edge,
// noise rate, refractory period, seeded determinism.
#include "imacatch/perception/event_camera_model.hpp"

#include <gtest/gtest.h>

#include <set>

namespace ip = imacatch::perception;

namespace {
ip::PinholeCamera cam() { return ip::PinholeCamera::looking_at({1.5, 0, 0.5}, {0, 0, 0.5}, {0, 0, 1}, 600.0, 640, 480); }
}  // namespace

TEST(EventCameraModel, MovingBallGivesEdgeEventsWithSubMillisecondTimes) {
  ip::EventCameraSettings s;
  s.noise_rate_hz = 0.0;
  ip::EventCameraModel m(cam(), {}, s);
  m.reset({0, 0, 0.5}, 0);
  std::vector<ip::Event> ev;
  std::set<std::int64_t> residues;
  std::size_t on_right = 0, off_left = 0, total = 0;
  for (int k = 1; k <= 20; ++k) {
    const Eigen::Vector3d c(0, 0.001 * k, 0.5);  // 1 m/s to image right
    m.step(c, k * 1000, ev);
    const Eigen::Vector3d d = m.ball_image(c);
    for (std::size_t i = 0; i < ev.size(); ++i) {
      const auto& e = ev[i];
      EXPECT_GT(e.t, (k - 1) * 1000 - 1);
      EXPECT_LE(e.t, k * 1000);
      if (i) {
        EXPECT_LE(ev[i - 1].t, e.t);
      }
      residues.insert(e.t % 1000);
      // The ball (bright) moves right: ON at its right (leading) edge, OFF at the left.
      if (e.x > d.x() && e.p == 1) ++on_right;
      if (e.x < d.x() && e.p == 0) ++off_left;
      ++total;
    }
  }
  EXPECT_GT(total, 500u);
  EXPECT_GT(residues.size(), 100u);  // timestamps spread inside the 1 ms steps
  EXPECT_GT(on_right + off_left, total * 9 / 10);
}

TEST(EventCameraModel, NoiseRateAndSeed) {
  ip::EventCameraSettings s;
  s.noise_rate_hz = 1.0;
  s.refractory_us = 0.0;
  s.seed = 7;
  ip::EventCameraModel a(cam(), {}, s), b(cam(), {}, s);
  a.reset({5, 0, 0.5}, 0);  // ball behind the camera's view: noise only
  b.reset({5, 0, 0.5}, 0);
  std::vector<ip::Event> ea, eb;
  std::size_t n = 0;
  for (int k = 1; k <= 100; ++k) {
    a.step({5, 0, 0.5}, k * 1000, ea);
    b.step({5, 0, 0.5}, k * 1000, eb);
    ASSERT_EQ(ea.size(), eb.size());
    for (std::size_t i = 0; i < ea.size(); ++i) EXPECT_EQ(ea[i].t, eb[i].t);
    n += ea.size();
  }
  const double expected = 640.0 * 480 * 1.0 * 0.1;  // 0.1 s
  EXPECT_NEAR(static_cast<double>(n), expected, 5.0 * std::sqrt(expected));
}

TEST(EventCameraModel, RefractoryPeriodSpacesPixelEvents) {
  ip::EventCameraSettings s;
  s.noise_rate_hz = 0.0;
  s.refractory_us = 500.0;
  s.contrast_on = s.contrast_off = 0.05;  // many crossings per pixel per edge
  ip::EventCameraModel m(cam(), {}, s);
  m.reset({0, 0, 0.5}, 0);
  std::vector<ip::Event> ev;
  std::vector<std::int64_t> last(640 * 480, -1000000);
  for (int k = 1; k <= 30; ++k) {
    m.step({0, 0.003 * k, 0.5}, k * 1000, ev);
    for (const auto& e : ev) {
      auto& l = last[e.y * 640 + e.x];
      EXPECT_GE(e.t - l, 499);
      l = e.t;
    }
  }
}
