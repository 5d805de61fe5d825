// The 32-bit time surface (surface_view.hpp, eros.hpp) against a 64-bit one: streams longer than
// 2^32 µs, with jumps past the horizon and small backward steps, so that the epoch moves many
// times; and PUCK on a stream whose epoch moves while it tracks, against the same stream at
// other absolute times (its results depend on time differences only).
#include "imacatch/error.hpp"
#include "imacatch/perception/eros.hpp"
#include "imacatch/perception/puck.hpp"
#include "imacatch/perception/puck_pipeline.hpp"
#include "sim_scenarios.hpp"

#include <gtest/gtest.h>

#include <random>
#include <set>
#include <vector>

namespace ip = imacatch::perception;

namespace {

constexpr std::int64_t kH = ip::kTimeHorizonUs;

// A burst of n events on a w x h sensor from time t on: steps of 0..50 µs, one in eight 0..30 µs
// backwards (as real readers deliver them).
std::vector<ip::Event> burst(std::mt19937& rng, int w, int h, std::int64_t& t, int n) {
  std::vector<ip::Event> ev(static_cast<std::size_t>(n));
  for (auto& e : ev) {
    t += rng() % 8 == 0 ? -static_cast<std::int64_t>(rng() % 31) : static_cast<std::int64_t>(rng() % 51);
    e.t = t;
    e.x = static_cast<std::uint16_t>(rng() % static_cast<unsigned>(w));
    e.y = static_cast<std::uint16_t>(rng() % static_cast<unsigned>(h));
  }
  return ev;
}

}  // namespace

TEST(TimeSurface, StampsEqualA64BitSurfaceAcrossEpochMoves) {
  const int w = 40, h = 30;
  ip::Eros eros(w, h);
  std::vector<std::int64_t> truth(static_cast<std::size_t>(w * h), ip::kNever);  // the 64-bit surface
  std::mt19937 rng(11);
  // Jumps between bursts: none, small, below, at and far beyond the horizon (3.5 H > 2^32 µs).
  const std::int64_t jumps[] = {0, 97, kH / 3, (7 * kH) / 10, kH - 40, kH + 5, 2 * kH, (7 * kH) / 2};
  std::int64_t t = -3 * kH;  // negative times too
  std::set<std::int64_t> epochs;
  for (int b = 0; b < 80; ++b) {
    t += jumps[rng() % std::size(jumps)];
    const auto ev = burst(rng, w, h, t, 300);
    const std::span<const ip::Event> all(ev);
    eros.update_until(all.first(150), std::numeric_limits<std::int64_t>::max());
    for (const auto& e : all.subspan(150)) eros.update(e);
    for (const auto& e : ev) truth[static_cast<std::size_t>(e.y * w + e.x)] = e.t;
    epochs.insert(eros.epoch());
    const std::int64_t latest = eros.latest_time();
    const ip::SurfaceView v = eros.view();
    // Every pixel: no event, the exact time, or (kTimeHorizonUs old, give or take the backward
    // steps: 1000 µs of margin) ancient at epoch + 1.
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::int64_t want = truth[static_cast<std::size_t>(y * w + x)], got = eros.last_time(x, y);
        ASSERT_EQ(v.time(x, y), got);
        if (want == ip::kNever || latest - want < kH - 1000) {
          ASSERT_EQ(got, want) << "pixel " << x << "," << y << " burst " << b;
        } else if (got != want) {
          ASSERT_EQ(got, eros.epoch() + 1) << "pixel " << x << "," << y << " burst " << b;
          ASSERT_LE(want, eros.epoch() + 1);
        }
      }
    // "Fired after `since`" for thresholds within the horizon, as PUCK asks it.
    for (int k = 0; k < 8; ++k) {
      const std::int64_t since = latest - static_cast<std::int64_t>(rng() % static_cast<unsigned>(kH - 1000));
      int want = 0, got = 0;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          want += truth[static_cast<std::size_t>(y * w + x)] > since;
          got += *v.stamp_row(x, y) > v.stamp_after(since);
        }
      ASSERT_EQ(got, want) << "since " << since << " burst " << b;
    }
  }
  EXPECT_GT(t, 3 * kH + (std::int64_t{1} << 32));  // a stream longer than 2^32 µs after t = 0
  EXPECT_GE(epochs.size(), 20u);                     // the epoch moved many times
  eros.clear();
  EXPECT_EQ(eros.last_time(0, 0), ip::kNever);
}

namespace {
// The drop scenario's events (0.12 s), a lone event at the sensor's corner `lead_us` before them,
// all shifted by `offset` µs.
std::vector<ip::Event> drop_stream(std::int64_t offset, std::int64_t lead_us) {
  auto s = ip::sim::drop();
  ip::EventCameraModel cam(s.camera, s.scene, s.events);
  std::vector<ip::Event> all, ev;
  cam.reset(s.ball(0.0), 0);
  for (int k = 1; k <= 120; ++k) {
    cam.step(s.ball(k * 1e-3), static_cast<std::int64_t>(k) * 1000, ev);
    all.insert(all.end(), ev.begin(), ev.end());
  }
  ip::Event corner;
  corner.t = all.front().t - lead_us;
  all.insert(all.begin(), corner);
  for (auto& e : all) e.t += offset;
  return all;
}

std::vector<ip::TrackOutput> track(const std::vector<ip::Event>& ev, bool threaded, std::int64_t& epoch_end) {
  std::vector<ip::TrackOutput> out;
  ip::PipelineSettings ps;
  ps.threaded = threaded;
  ip::PuckPipeline pipe(640, 480, {}, {}, ps, [&](const ip::TrackOutput& o) { out.push_back(o); });
  for (std::size_t i = 0; i < ev.size(); i += 997)  // chunks as a reader delivers them
    pipe.push(std::span<const ip::Event>(ev).subspan(i, std::min<std::size_t>(997, ev.size() - i)));
  pipe.finish();
  epoch_end = pipe.eros().epoch();
  return out;
}
}  // namespace

// The reference stream keeps its first epoch (the corner event is 1 s before the ball, older
// than every recency window either way); the shifted one is past 2^32 µs and its corner event
// is placed so that the epoch moves 60 ms into the ball's stream, while the tracker follows it.
TEST(TimeSurface, PuckTracksTheSameWhenTheEpochMovesWhileTracking) {
  const std::int64_t offset = (std::int64_t{1} << 32) + 12345;
  std::int64_t ref_epoch = 0, shifted_epoch = 0;
  const auto ref_ev = drop_stream(0, 1'000'000);
  const auto shifted_ev = drop_stream(offset, kH - kH % 250 - 60'000);  // whole ticks: the same tick phase
  const std::int64_t first_epoch = shifted_ev.front().t - kH;
  for (bool threaded : {false, true}) {
    const auto ref = track(ref_ev, threaded, ref_epoch);
    const auto shifted = track(shifted_ev, threaded, shifted_epoch);
    EXPECT_EQ(ref_epoch, ref_ev.front().t - kH);  // never moved
    EXPECT_GT(shifted_epoch, first_epoch);         // moved during the ball's stream
    ASSERT_EQ(ref.size(), shifted.size());
    std::size_t valid = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
      const auto &a = ref[i].estimate, &b = shifted[i].estimate;
      ASSERT_EQ(b.t_us - a.t_us, offset) << i;
      ASSERT_EQ(a.status, b.status) << i;
      ASSERT_EQ(a.u, b.u) << i;
      ASSERT_EQ(a.v, b.v) << i;
      ASSERT_EQ(a.confidence, b.confidence) << i;
      ASSERT_EQ(a.radius_px, b.radius_px) << i;
      valid += a.valid();
    }
    EXPECT_GT(valid, ref.size() * 3 / 4) << "the tracker follows the ball";
  }
}

TEST(TimeSurface, PuckRejectsAgesBeyondHalfTheHorizon) {
  ip::PuckSettings s;
  s.tau_max_us = kH;
  EXPECT_THROW(ip::PuckTracker(64, 48, s), imacatch::ConfigError);
  s = {};
  s.recency_span = 1e4;  // 1e4 x 200 ms > H / 2
  EXPECT_THROW(ip::PuckTracker(64, 48, s), imacatch::ConfigError);
  s = {};
  s.lost_after_us = kH + 2;
  EXPECT_THROW(ip::PuckTracker(64, 48, s), imacatch::ConfigError);
  s.lost_after_us = kH;  // half of it is within
  EXPECT_NO_THROW(ip::PuckTracker(64, 48, s));
}
