// EROS thread + tracker thread hand-off (see puck_pipeline.hpp).
#include "imacatch/error.hpp"
#include "imacatch/perception/puck_pipeline.hpp"

#include <algorithm>
#include <cstring>

namespace imacatch::perception {

PuckPipeline::PuckPipeline(int width, int height, ErosSettings eros, PuckSettings puck, PipelineSettings pipe, Sink sink)
    : eros_(width, height, eros), puck_(width, height, puck), ps_(pipe), sink_(std::move(sink)) {
  if (ps_.period_us <= 0) throw ConfigError("PuckPipeline.period_us", "must be positive");
  if (!ps_.threaded) return;  // one thread: the tracker reads the live surfaces
  snap_eros_.assign(static_cast<std::size_t>(width) * height, 0.0f);
  snap_stamps_.assign(static_cast<std::size_t>(width) * height, kStampNever);
  thread_ = std::thread([this] { worker(); });
}

PuckPipeline::~PuckPipeline() {
  if (thread_.joinable()) {
    wait_idle();
    state_.store(2, std::memory_order_release);
    state_.notify_one();
    thread_.join();
  }
}

namespace {
// Spins briefly (a tick is tens of µs), then sleeps on the atomic.
int wait_while(std::atomic<int>& a, int value) noexcept {
  int s;
  for (int i = 0; i < 4000; ++i)
    if ((s = a.load(std::memory_order_acquire)) != value) return s;
  while ((s = a.load(std::memory_order_acquire)) == value) a.wait(value, std::memory_order_acquire);
  return s;
}
}  // namespace

void PuckPipeline::wait_idle() noexcept { wait_while(state_, 1); }

void PuckPipeline::worker() noexcept {
  for (;;) {
    if (wait_while(state_, 0) == 2) return;
    run_step();
    state_.store(0, std::memory_order_release);
    state_.notify_one();
  }
}

void PuckPipeline::run_step() noexcept {
  TrackOutput out;
  out.estimate = puck_.step(snap_);
  out.latency_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - snap_wall_).count();
  if (sink_) sink_(out);
}

// The view the tracker reads at tick t: on one thread the live surfaces (nothing changes them
// until the step returns), on two a copy of the requested rect (the reader goes on updating).
void PuckPipeline::take_snapshot(std::int64_t t) noexcept {
  snap_wall_ = std::chrono::steady_clock::now();
  const PixelRect r = puck_.requested_rect();
  const SurfaceView live = eros_.view(puck_.settings().detect_events);
  const int W = eros_.width();
  if (ps_.threaded) {
    for (int y = r.y0; y < r.y0 + r.h; ++y) {
      std::memcpy(snap_eros_.data() + static_cast<std::size_t>(y) * W + r.x0, live.eros + y * live.stride + r.x0,
                  sizeof(float) * static_cast<std::size_t>(r.w));
      std::memcpy(snap_stamps_.data() + static_cast<std::size_t>(y) * W + r.x0, live.stamps + y * live.tstride + r.x0,
                  sizeof(std::int32_t) * static_cast<std::size_t>(r.w));
    }
    snap_.eros = snap_eros_.data() + static_cast<std::size_t>(r.y0) * W + r.x0;
    snap_.stamps = snap_stamps_.data() + static_cast<std::size_t>(r.y0) * W + r.x0;
    snap_.stride = W;
    snap_.tstride = W;
  } else {
    snap_.eros = live.eros + r.y0 * live.stride + r.x0;
    snap_.stamps = live.stamps + r.y0 * live.tstride + r.x0;
    snap_.stride = live.stride;
    snap_.tstride = live.tstride;
  }
  snap_.epoch = live.epoch;
  snap_.rect = r;
  snap_.sensor_width = W;
  snap_.sensor_height = eros_.height();
  snap_.t_now = t;
  snap_.t_recent_global = live.t_recent_global;
}

void PuckPipeline::tick(std::int64_t t) noexcept {
  if (ps_.threaded) wait_idle();  // the tracker is idle from here on: its state may be read
  if (puck_.status() == PuckStatus::searching) {
    if (!detect_due_ && t - last_detect_ < puck_.settings().detect_period_us) return;
    last_detect_ = t;
    detect_due_ = false;
  }
  ++ticks_;
  take_snapshot(t);
  if (ps_.threaded) {
    state_.store(1, std::memory_order_release);
    state_.notify_one();
  } else {
    run_step();
  }
}

// EROS takes the events between two ticks in one call (Eros::update_until); the tick runs
// before the first event at or after its time.
void PuckPipeline::push(std::span<const Event> events) noexcept {
  const int W = eros_.width(), H = eros_.height();
  std::size_t i = 0;
  if (!started_) {
    while (i < events.size() && (events[i].x >= W || events[i].y >= H)) ++i;
    if (i == events.size()) return;
    started_ = true;
    next_tick_ = events[i].t + ps_.period_us;
    last_detect_ = events[i].t;
  }
  while (i < events.size()) {
    i += eros_.update_until(events.subspan(i), next_tick_);
    if (i == events.size()) break;
    const Event& e = events[i];  // the first event at or after the tick
    if (e.t - next_tick_ > 1000 * ps_.period_us)  // long gap: skip ahead
      next_tick_ += ((e.t - next_tick_) / ps_.period_us - 10) * ps_.period_us;
    while (e.t >= next_tick_) {
      tick(next_tick_);
      next_tick_ += ps_.period_us;
    }
  }
}

void PuckPipeline::finish() noexcept {
  if (started_ && eros_.latest_time() > next_tick_ - ps_.period_us) {
    detect_due_ = true;
    tick(eros_.latest_time());
  }
  if (ps_.threaded) wait_idle();
}

}  // namespace imacatch::perception
