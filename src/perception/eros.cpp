// EROS update (per event: decay the k x k patch by d = param^(1/k), set the event pixel to 1).
#include "imacatch/error.hpp"
#include "imacatch/perception/eros.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace imacatch::perception {

Eros::Eros(int width, int height, ErosSettings s)
    : width_(width), height_(height), k_(s.kernel_size), half_(s.kernel_size / 2) {
  if (width <= 0 || height <= 0 || width > 8192 || height > 8192)
    throw ConfigError("Eros", "sensor size must be 1..8192");
  if (k_ < 3 || k_ > 15 || k_ % 2 == 0) throw ConfigError("Eros.kernel_size", "must be odd, 3..15");
  if (!(s.decay_param > 0.0 && s.decay_param < 1.0)) throw ConfigError("Eros.decay_param", "must be in (0, 1)");
  decay_ = std::pow(s.decay_param, 1.0 / k_);
  pad_ = half_ + 1;
  // Row: pad_ | width_ | pad_, then room for the last block; rows start on a block boundary.
  const std::size_t row = static_cast<std::size_t>(width_ + 2 * pad_ + kLanes * kMaxBlocks);
  stride_ = (row + kLanes - 1) / kLanes * kLanes;
  surface_.assign(stride_ * static_cast<std::size_t>(height_ + 2 * pad_ + 1), 0.0f);
  stamps_.assign(static_cast<std::size_t>(width_) * height_, kStampNever);
  recent_.assign(kRecent, kNever);
  const float d = static_cast<float>(decay_);
  for (int a = 0; a < kLanes; ++a)
    for (int i = 0; i < kMaxBlocks * kLanes; ++i) {
      const bool event = i == a + half_;
      tables_[a][0][i] = i >= a && i < a + k_ ? d : 1.0f;  // factor
      tables_[a][1][i] = event ? 0.0f : tables_[a][0][i];  // centre
      tables_[a][2][i] = event ? 1.0f : 0.0f;              // set
    }
}

void Eros::clear() noexcept {
  std::fill(surface_.begin(), surface_.end(), 0.0f);
  std::fill(stamps_.begin(), stamps_.end(), kStampNever);
  std::fill(recent_.begin(), recent_.end(), kNever);
  count_ = 0;
  latest_ = kNever;
  epoch_ = kNever;
}

namespace {
constexpr std::int64_t kStampMax = std::numeric_limits<std::int32_t>::max();

// The stamp of an event at epoch + rel (rel <= kStampMax): rel, or kStampAncient for an event at
// or before epoch + 1.
std::int32_t stamp_of(std::int64_t rel) noexcept {
  return static_cast<std::int32_t>(std::max<std::int64_t>(rel, kStampAncient));
}
}  // namespace

// Moves the epoch to t - kTimeHorizonUs (an event at t would not fit): every stamp keeps its
// time exactly or, kTimeHorizonUs or more before t, becomes kStampAncient.
void Eros::move_epoch(std::int64_t t) noexcept {
  const std::int64_t epoch = t - kTimeHorizonUs, shift = epoch - epoch_;
  epoch_ = epoch;
  if (count_ == 0) return;  // no stamp yet
  for (std::int32_t& s : stamps_)
    if (s != kStampNever) s = stamp_of(s - shift);
}

std::int64_t Eros::last_time(int x, int y) const noexcept {
  const std::int32_t s = stamps_[static_cast<std::size_t>(y) * width_ + x];
  return s == kStampNever ? kNever : epoch_ + s;
}

namespace {
// A row of 4-float blocks: v = v * f, or (v * c) | m on the event's row (exact: f is d or 1; c is
// f with 0 at the event pixel, where v * 0 = +0 as every value is in [0, 1], and m holds the bits
// of 1 there and 0 elsewhere). The or sets the pixel one operation after the product (a max
// would take a second multiply's latency on the chain through overlapping patches).
using Block = float __attribute__((vector_size(16)));
using Bits = std::int32_t __attribute__((vector_size(16)));

// The k x k patch around the event at (x, y) (sensor pixels), for a compile-time k: each row's
// blocks multiplied by the row factors for the patch's first lane, the event's row by the centre
// factors and or-ed with the set pattern. `surface` is the padded surface (rows `step` blocks
// apart, pad pixels); `tables` holds factor, centre and set rows for each first lane.
template <int K>
[[gnu::always_inline]] inline void decay_patch(Block* surface, std::size_t step, int pad, const float* tables,
                                               std::size_t table_stride, int x, int y) noexcept {
  constexpr int kLanes = 4;
  constexpr int kBlocks = (K + kLanes - 1 + kLanes - 1) / kLanes;  // a patch starting at any lane
  const std::size_t column = static_cast<std::size_t>(x + pad - K / 2);
  // (Loaded as values, not copied into arrays with memcpy: those went through the stack.)
  const Block* const ta = reinterpret_cast<const Block*>(tables + column % kLanes * 3 * table_stride);
  const std::size_t tb = table_stride / kLanes;  // blocks between the tables
  Block f[kBlocks], c[kBlocks];
  Bits m[kBlocks];
  for (int b = 0; b < kBlocks; ++b) f[b] = ta[b], c[b] = ta[tb + b], m[b] = reinterpret_cast<Bits>(ta[2 * tb + b]);
  Block* row = surface + static_cast<std::size_t>(y + pad - K / 2) * step + column / kLanes;
  for (int r = 0; r < K; ++r, row += step)
    for (int b = 0; b < kBlocks; ++b) {
      if (r == K / 2) {
        const Bits v = reinterpret_cast<Bits>(row[b] * c[b]);
        row[b] = reinterpret_cast<Block>(v | m[b]);
      } else {
        row[b] = row[b] * f[b];
      }
    }
}
}  // namespace

// The per-event loop for a compile-time k. The state is held in locals (the surface's stores
// could alias the members).
template <int K>
std::size_t Eros::apply(std::span<const Event> events, std::int64_t t_stop) noexcept {
  static_assert((K + 6) / kLanes <= kMaxBlocks);
  const std::size_t step = stride_ / kLanes, w = static_cast<std::size_t>(width_);
  const int width = width_, height = height_, pad = pad_;
  Block* const surface = reinterpret_cast<Block*>(surface_.data());
  const float* const tables = &tables_[0][0][0];
  std::int32_t* const stamps = stamps_.data();
  std::int64_t* const recent = recent_.data();
  std::uint64_t count = count_;
  std::int64_t latest = latest_, epoch = epoch_;
  std::size_t i = 0;
  for (; i < events.size(); ++i) {
    const Event& e = events[i];
    if (e.x >= width || e.y >= height) continue;
    if (e.t >= t_stop) break;
    decay_patch<K>(surface, step, pad, tables, kMaxBlocks * kLanes, e.x, e.y);
    if (e.t - epoch > kStampMax) [[unlikely]] {
      count_ = count;
      move_epoch(e.t);
      epoch = epoch_;
    }
    stamps[static_cast<std::size_t>(e.y) * w + e.x] = stamp_of(e.t - epoch);
    recent[count & (kRecent - 1)] = e.t;
    ++count;
    latest = e.t;
  }
  count_ = count;
  latest_ = latest;
  return i;
}

std::size_t Eros::update_until(std::span<const Event> events, std::int64_t t_stop) noexcept {
  switch (k_) {
    case 3: return apply<3>(events, t_stop);
    case 5: return apply<5>(events, t_stop);
    case 7: return apply<7>(events, t_stop);
    case 9: return apply<9>(events, t_stop);
    case 11: return apply<11>(events, t_stop);
    case 13: return apply<13>(events, t_stop);
    default: return apply<15>(events, t_stop);
  }
}

void Eros::update(int x, int y, std::int64_t t) noexcept {
  Block* const surface = reinterpret_cast<Block*>(surface_.data());
  const std::size_t step = stride_ / kLanes, ts = kMaxBlocks * kLanes;
  const float* tb = &tables_[0][0][0];
  switch (k_) {
    case 3: decay_patch<3>(surface, step, pad_, tb, ts, x, y); break;
    case 5: decay_patch<5>(surface, step, pad_, tb, ts, x, y); break;
    case 7: decay_patch<7>(surface, step, pad_, tb, ts, x, y); break;
    case 9: decay_patch<9>(surface, step, pad_, tb, ts, x, y); break;
    case 11: decay_patch<11>(surface, step, pad_, tb, ts, x, y); break;
    case 13: decay_patch<13>(surface, step, pad_, tb, ts, x, y); break;
    default: decay_patch<15>(surface, step, pad_, tb, ts, x, y); break;
  }
  if (t - epoch_ > kStampMax) [[unlikely]]
    move_epoch(t);
  stamps_[static_cast<std::size_t>(y) * width_ + x] = stamp_of(t - epoch_);
  recent_[count_ & (kRecent - 1)] = t;
  ++count_;
  latest_ = t;
}

std::int64_t Eros::recent_time(int n) const noexcept {
  n = std::clamp(n, 1, kRecent);
  if (count_ < static_cast<std::uint64_t>(n)) return kNever;
  return recent_[(count_ - static_cast<std::uint64_t>(n)) & (kRecent - 1)];
}

SurfaceView Eros::view(int recent_n) const noexcept {
  SurfaceView v;
  v.eros = surface_.data() + index(0, 0);
  v.stamps = stamps_.data();
  v.epoch = epoch_;
  v.stride = static_cast<std::ptrdiff_t>(stride_);
  v.tstride = width_;
  v.rect = {0, 0, width_, height_};
  v.sensor_width = width_;
  v.sensor_height = height_;
  v.t_now = latest_;
  v.t_recent_global = recent_time(recent_n);
  return v;
}

}  // namespace imacatch::perception
