#pragma once
// A read-only window onto an EROS surface and its time surface: the values of pixels
// (x, y) in rect, at eros[(y - y0) * stride + (x - x0)] and stamps[(y - y0) * tstride + (x - x0)].
// PUCK reads only views, so it runs the same on the live surface and on a snapshot copy.
//
// The time surface holds 32-bit stamps (half the bytes of 64-bit times): a pixel's last event
// was at epoch + stamp. Stamp kStampNever marks a pixel without event; kStampAncient one whose
// event lies more than kTimeHorizonUs before t_now (its exact time was dropped when the epoch
// moved, see Eros). So every comparison of a pixel's time with a time within kTimeHorizonUs of
// t_now, and every age below kTimeHorizonUs, is exact.
#include <algorithm>
#include <cstdint>
#include <limits>

namespace imacatch::perception {

inline constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::min() / 4;

inline constexpr std::int32_t kStampNever = 0;
inline constexpr std::int32_t kStampAncient = 1;
// Events at least this old keep their exact time (t_now - epoch >= kTimeHorizonUs; 17.9 min).
inline constexpr std::int64_t kTimeHorizonUs = std::int64_t{1} << 30;

struct PixelRect {
  int x0 = 0, y0 = 0, w = 0, h = 0;
  bool contains(int x, int y) const noexcept { return x >= x0 && y >= y0 && x < x0 + w && y < y0 + h; }
};

struct SurfaceView {
  const float* eros = nullptr;
  const std::int32_t* stamps = nullptr;  // time surface: t = epoch + stamp
  std::int64_t epoch = 0;
  std::ptrdiff_t stride = 0;   // floats between rows of eros
  std::ptrdiff_t tstride = 0;  // stamps between rows of stamps
  PixelRect rect;              // pixels covered
  int sensor_width = 0, sensor_height = 0;
  std::int64_t t_now = 0;            // time of the newest event in the surface
  std::int64_t t_recent_global = kNever;  // time of the n-th most recent event (PuckSettings::detect_events)

  float value(int x, int y) const noexcept { return eros[(y - rect.y0) * stride + (x - rect.x0)]; }
  const std::int32_t* stamp_row(int x, int y) const noexcept { return stamps + (y - rect.y0) * tstride + (x - rect.x0); }
  std::int64_t time_of(std::int32_t stamp) const noexcept { return stamp == kStampNever ? kNever : epoch + stamp; }
  std::int64_t time(int x, int y) const noexcept { return time_of(*stamp_row(x, y)); }
  // A pixel's last event is after t iff its stamp > stamp_after(t) (a pixel without event never is).
  std::int32_t stamp_after(std::int64_t t) const noexcept {
    return static_cast<std::int32_t>(std::clamp<std::int64_t>(t - epoch, 0, std::numeric_limits<std::int32_t>::max()));
  }
};

}  // namespace imacatch::perception
