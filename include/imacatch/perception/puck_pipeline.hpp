#pragma once
// The two threads of PUCK: the caller's thread updates EROS per event; at every tick of event
// time (period_us, 250 µs = 4 kHz by default) it copies the pixels the tracker asked for
// (PuckTracker::requested_rect) into a snapshot and hands it to the tracker thread, then goes on
// with the next events while the tracker runs. Hand-off: one atomic state word (idle / work /
// quit) with C++20 atomic wait/notify; no locks, no allocation per event or per tick.
// Back-pressure: a tick waits until the tracker has finished the previous one, so the output
// is identical to the deterministic single-thread mode (threaded = false), which runs the same
// step inline on the live surfaces (no copy). While searching, ticks happen at most every detect_period_us.
// Gaps in the stream longer than 1000 periods are skipped (ticks resume 10 periods before the
// next event).
#include "imacatch/perception/eros.hpp"
#include "imacatch/perception/puck.hpp"

#include <atomic>
#include <chrono>
#include <functional>
#include <span>
#include <thread>
#include <vector>

namespace imacatch::perception {

struct PipelineSettings {
  std::int64_t period_us = 250;
  bool threaded = true;
};

struct TrackOutput {
  PuckEstimate estimate;
  std::int64_t latency_ns = 0;  // wall time from the tick's last event being applied to the estimate
};

class PuckPipeline {
public:
  using Sink = std::function<void(const TrackOutput&)>;  // runs on the tracker thread
  PuckPipeline(int width, int height, ErosSettings eros, PuckSettings puck, PipelineSettings pipe, Sink sink);
  ~PuckPipeline();
  PuckPipeline(const PuckPipeline&) = delete;
  PuckPipeline& operator=(const PuckPipeline&) = delete;

  // Events in time order with coordinates inside the sensor (others are ignored).
  void push(std::span<const Event> events) noexcept;
  // Runs the final tick (at the last event's time) and waits for the tracker.
  void finish() noexcept;

  const Eros& eros() const noexcept { return eros_; }
  const PuckTracker& tracker() const noexcept { return puck_; }
  std::uint64_t ticks() const noexcept { return ticks_; }

private:
  void tick(std::int64_t t) noexcept;
  void take_snapshot(std::int64_t t) noexcept;
  void run_step() noexcept;
  void worker() noexcept;
  void wait_idle() noexcept;

  Eros eros_;
  PuckTracker puck_;
  PipelineSettings ps_;
  Sink sink_;
  std::vector<float> snap_eros_;
  std::vector<std::int32_t> snap_stamps_;
  SurfaceView snap_;
  std::chrono::steady_clock::time_point snap_wall_;
  std::int64_t next_tick_ = 0, last_detect_ = 0;
  bool started_ = false, detect_due_ = true;
  std::uint64_t ticks_ = 0;
  std::atomic<int> state_{0};  // 0 idle, 1 work, 2 quit
  std::thread thread_;
};

}  // namespace imacatch::perception
