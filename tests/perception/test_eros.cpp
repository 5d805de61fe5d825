// EROS against a direct oracle of its definition: per event, every pixel of the k x k patch
// (clipped to the sensor) is multiplied by d = param^(1/k) and the event pixel is set to 1.
#include "imacatch/perception/eros.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

namespace ip = imacatch::perception;

namespace {
struct Oracle {
  int w, h, k;
  float d;
  std::vector<float> v;
  Oracle(int w_, int h_, int k_, double param)
      : w(w_), h(h_), k(k_), d(static_cast<float>(std::pow(param, 1.0 / k_))), v(static_cast<std::size_t>(w_ * h_), 0.0f) {}
  void update(int x, int y) {
    for (int yy = y - k / 2; yy <= y + k / 2; ++yy)
      for (int xx = x - k / 2; xx <= x + k / 2; ++xx)
        if (xx >= 0 && yy >= 0 && xx < w && yy < h) v[static_cast<std::size_t>(yy * w + xx)] *= d;
    v[static_cast<std::size_t>(y * w + x)] = 1.0f;
  }
};

// Events clustered like a moving edge (consecutive patches overlap) plus uniform ones, some on
// the sensor's border.
std::vector<ip::Event> stream(int w, int h, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<ip::Event> ev;
  int cx = w / 2, cy = h / 2;
  for (int i = 0; i < n; ++i) {
    ip::Event e;
    e.t = i;
    if (rng() % 4 == 0) {
      e.x = static_cast<std::uint16_t>(rng() % static_cast<unsigned>(w));
      e.y = static_cast<std::uint16_t>(rng() % static_cast<unsigned>(h));
    } else {
      cx = std::clamp(cx + static_cast<int>(rng() % 5) - 2, 0, w - 1);
      cy = std::clamp(cy + static_cast<int>(rng() % 5) - 2, 0, h - 1);
      e.x = static_cast<std::uint16_t>(cx);
      e.y = static_cast<std::uint16_t>(cy);
    }
    ev.push_back(e);
  }
  return ev;
}
}  // namespace

TEST(Eros, EqualsTheDefinitionBitForBit) {
  for (int k : {3, 5, 7, 9, 11, 13, 15})
    for (auto [w, h] : {std::pair{37, 23}, std::pair{64, 48}}) {
      ip::ErosSettings s;
      s.kernel_size = k;
      ip::Eros eros(w, h, s);
      Oracle oracle(w, h, k, s.decay_param);
      const auto ev = stream(w, h, 20000, static_cast<unsigned>(k * 100 + w));
      // Half through update_until (in two calls), half one event at a time.
      const std::span<const ip::Event> all(ev);
      const std::size_t first = eros.update_until(all.first(ev.size() / 2), 5000);
      ASSERT_EQ(first, 5000u);
      EXPECT_EQ(eros.update_until(all.subspan(first, ev.size() / 2 - first), 1 << 30), ev.size() / 2 - first);
      for (std::size_t i = ev.size() / 2; i < ev.size(); ++i) eros.update(ev[i]);
      for (const auto& e : ev) oracle.update(e.x, e.y);
      int mismatches = 0;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const float a = eros.at(x, y), b = oracle.v[static_cast<std::size_t>(y * w + x)];
          mismatches += std::memcmp(&a, &b, sizeof a) != 0;
        }
      EXPECT_EQ(mismatches, 0) << "k " << k << ", " << w << " x " << h;
      EXPECT_EQ(eros.latest_time(), ev.back().t);
      EXPECT_EQ(eros.last_time(ev.back().x, ev.back().y), ev.back().t);
    }
}

TEST(Eros, DecaysByPowersOfD) {
  // n events next to a pixel decay it to d^n (closed form, up to float rounding).
  ip::Eros eros(32, 32);
  eros.update(10, 10, 0);
  for (int n = 1; n <= 40; ++n) {
    eros.update(11 + n % 3, 9 + n % 2, n);
    EXPECT_NEAR(eros.at(10, 10), std::pow(eros.decay(), n), 1e-5 * std::pow(eros.decay(), n)) << n;
  }
  EXPECT_FLOAT_EQ(eros.at(11 + 40 % 3, 9), 1.0f);
  EXPECT_EQ(eros.at(20, 20), 0.0f);  // outside every patch
}

TEST(Eros, UpdateUntilStopsAtTheTimeAndSkipsOutsideEvents) {
  ip::Eros eros(16, 16);
  std::vector<ip::Event> ev(5);
  for (int i = 0; i < 5; ++i) ev[static_cast<std::size_t>(i)].t = 10 * i;
  ev[1].x = 16;  // outside: skipped even past t_stop
  ev[1].t = 100;
  EXPECT_EQ(eros.update_until(ev, 30), 3u);  // events 0, (1 skipped), 2; stops at t = 30
  EXPECT_EQ(eros.latest_time(), 20);
  EXPECT_EQ(eros.recent_time(1), 20);
  EXPECT_EQ(eros.recent_time(2), 0);
}
