#pragma once
// EROS, the Exponentially Reduced Ordinal Surface of PUCK (Gava et al.; paper section
// "Event-based perception"): per event, every pixel of the k x k patch around the event decays
// by d = param^(1/k) and the event pixel is set to the maximum 1.0. Defaults: k = 7,
// param = 0.3 (the lab's setting for fast objects; 0.1 forgets faster).
//
// Beside the surface, EROS keeps the time of the last event of every pixel (a time surface) and
// the times of the last 4096 events, which PUCK uses to weight the surface by recency.
// update() does not allocate, throw or log.
//
// Time surface: 32-bit stamps relative to an epoch (surface_view.hpp), t = epoch + stamp, with
// t_now - epoch >= kTimeHorizonUs. An event whose stamp would not fit in 31 bits (2^31 µs =
// 35.8 min after the epoch) first moves the epoch to t - kTimeHorizonUs and shifts every stamp
// by the difference, exactly; events that fall kTimeHorizonUs or more behind become
// kStampAncient. So the epoch moves once per 2^31 - kTimeHorizonUs µs (17.9 min) of event time
// (one pass over the surface), and any recording length works.
//
// Layout: each update multiplies the 4-float-aligned blocks that hold the patch's row by a
// per-lane factor (d inside the patch, 1 outside: exact) and sets the event pixel by a factor 0
// and an or with the bits of 1 (every value is in [0, 1]). So consecutive, overlapping patches are read back with the same
// aligned 16-byte accesses they were written with (no store-forwarding stalls); the values are
// bit-identical to decaying the k x k pixels one by one.
#include "imacatch/perception/event.hpp"
#include "imacatch/perception/surface_view.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace imacatch::perception {

struct ErosSettings {
  int kernel_size = 7;        // k (odd, 3..15)
  double decay_param = 0.3;   // d = decay_param^(1/k)
};

class Eros {
public:
  Eros(int width, int height, ErosSettings settings = {});  // throws ConfigError

  void update(int x, int y, std::int64_t t) noexcept;  // (x, y) must be inside the sensor
  void update(const Event& e) noexcept { update(e.x, e.y, e.t); }
  // Applies events in order, skipping those outside the sensor, up to the first inside one with
  // t >= t_stop (not applied); returns the number consumed (applied or skipped).
  std::size_t update_until(std::span<const Event> events, std::int64_t t_stop) noexcept;
  void clear() noexcept;

  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }
  float at(int x, int y) const noexcept { return surface_[index(x, y)]; }
  // kNever without event; epoch() + 1 for an event more than kTimeHorizonUs before latest_time().
  std::int64_t last_time(int x, int y) const noexcept;
  std::int64_t epoch() const noexcept { return epoch_; }
  std::int64_t latest_time() const noexcept { return latest_; }
  // Time of the n-th most recent event (n in 1..4096; older than all when fewer events came).
  std::int64_t recent_time(int n) const noexcept;
  // The whole surface as a view (valid until the next update from another thread);
  // t_recent_global = recent_time(recent_n).
  SurfaceView view(int recent_n = 1024) const noexcept;
  double decay() const noexcept { return decay_; }

private:
  template <int K>
  std::size_t apply(std::span<const Event> events, std::int64_t t_stop) noexcept;
  void move_epoch(std::int64_t t) noexcept;
  std::size_t index(int x, int y) const noexcept {
    return static_cast<std::size_t>(y + pad_) * stride_ + static_cast<std::size_t>(x + pad_);
  }

  static constexpr int kLanes = 4;     // floats per aligned block
  static constexpr int kMaxBlocks = 5;  // blocks of a row of the widest patch (k = 15)
  int width_, height_, k_, half_, pad_;
  std::size_t stride_;  // a multiple of kLanes
  double decay_;
  // tables_[a]: lanes of a row's blocks when the patch starts at lane a of its first block:
  // factor (d inside the patch, else 1), centre (the factor, 0 at the event pixel) and set (1 at
  // the event pixel, else 0).
  alignas(16) float tables_[kLanes][3][kMaxBlocks * kLanes];
  std::vector<float> surface_;     // padded: pad_ pixels on every side
  std::vector<std::int32_t> stamps_;  // width x height, kStampNever where no event yet
  std::int64_t epoch_ = kNever;      // the first event moves it
  static constexpr int kRecent = 4096;
  std::vector<std::int64_t> recent_;
  std::uint64_t count_ = 0;
  std::int64_t latest_ = kNever;
};

}  // namespace imacatch::perception
