// No heap allocation in the per-event EROS update, the per-tick PUCK step (tracking and
// detection) and the pipeline's per-event push.
#include "alloc_counter.hpp"
#include "imacatch/perception/eros.hpp"
#include "imacatch/perception/puck.hpp"
#include "imacatch/perception/puck_pipeline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace ip = imacatch::perception;

namespace {
// Events of a ring of radius r at (cx, cy) at time t.
void ring(std::vector<ip::Event>& out, double cx, double cy, double r, std::int64_t t) {
  for (int i = 0; i < 64; ++i) {
    const double a = 2 * M_PI * i / 64;
    ip::Event e;
    e.t = t;
    e.x = static_cast<std::uint16_t>(std::lround(cx + r * std::cos(a)));
    e.y = static_cast<std::uint16_t>(std::lround(cy + r * std::sin(a)));
    e.p = 1;
    out.push_back(e);
  }
}
}  // namespace

TEST(PerceptionAllocation, ErosUpdateAndPuckStepAllocateNothing) {
  ip::Eros eros(640, 480);
  ip::PuckTracker puck(640, 480);
  std::vector<ip::Event> ev;
  ev.reserve(1 << 16);
  for (int k = 0; k < 200; ++k) ring(ev, 100 + k, 200, 10, 1000 + k * 100);
  {
    imacatch::test::AllocationScope scope;
    for (const auto& e : ev) eros.update(e);
    EXPECT_EQ(scope.count(), 0u);
  }
  imacatch::test::AllocationScope scope;
  ip::PuckEstimate est = puck.step(eros.view());  // detection
  for (int k = 0; k < 100; ++k) est = puck.step(eros.view());
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_TRUE(est.valid());
  EXPECT_NEAR(est.u, 299, 3.0);
  EXPECT_NEAR(est.v, 200, 3.0);
}

// Moving the time surface's epoch (an event 2^31 µs after it) is part of the per-event update.
TEST(PerceptionAllocation, ErosEpochMoveAllocatesNothing) {
  ip::Eros eros(640, 480);
  std::vector<ip::Event> ev;
  ring(ev, 100, 200, 10, 1000);
  ring(ev, 100, 200, 10, 1000 + 3 * ip::kTimeHorizonUs);
  const std::int64_t first_epoch = 1000 - ip::kTimeHorizonUs;
  imacatch::test::AllocationScope scope;
  eros.update_until(std::span<const ip::Event>(ev).first(64), 2000);
  EXPECT_EQ(eros.epoch(), first_epoch);
  for (std::size_t i = 64; i < ev.size(); ++i) eros.update(ev[i]);
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(eros.epoch(), 1000 + 2 * ip::kTimeHorizonUs);
}

TEST(PerceptionAllocation, PipelinePushAllocatesNothing) {
  std::vector<ip::Event> ev;
  ev.reserve(1 << 16);
  for (int k = 0; k < 400; ++k) ring(ev, 100 + 0.5 * k, 200, 10, 1000 + k * 50);
  std::size_t outputs = 0;
  for (bool threaded : {false, true}) {
    ip::PipelineSettings ps;
    ps.threaded = threaded;
    ip::PuckPipeline pipe(640, 480, {}, {}, ps, [&](const ip::TrackOutput&) { ++outputs; });
    imacatch::test::AllocationScope scope;
    pipe.push(ev);
    pipe.finish();
    EXPECT_EQ(scope.count(), 0u) << (threaded ? "threaded" : "single thread");
  }
  EXPECT_GT(outputs, 100u);
}

// A ring growing from 10 to 15 px over 60 ms: the tracker's radius re-choice (every 10 ms) must
// follow it, inside the pipeline's per-event push (EROS batches between ticks), allocating nothing.
TEST(PerceptionAllocation, RadiusReChoiceInThePipelineAllocatesNothing) {
  std::vector<ip::Event> ev;
  ev.reserve(1 << 17);
  for (int k = 0; k < 1200; ++k) ring(ev, 200 + 0.05 * k, 200, 10.0 + 5.0 * k / 1200.0, 1000 + k * 50);
  ip::PipelineSettings ps;
  ps.threaded = false;
  ip::PuckEstimate last;
  ip::PuckPipeline pipe(640, 480, {}, {}, ps, [&](const ip::TrackOutput& o) { last = o.estimate; });
  imacatch::test::AllocationScope scope;
  pipe.push(ev);
  pipe.finish();
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_TRUE(last.valid());
  EXPECT_GT(last.radius_px, 12.0);  // re-chosen upwards from the detection's radius
  EXPECT_NEAR(last.u, 260, 3.0);
  EXPECT_NEAR(last.v, 200, 3.0);
}
