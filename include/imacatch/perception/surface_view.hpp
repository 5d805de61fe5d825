#pragma once
// A read-only window onto an EROS surface and its time surface: the values of pixels
// (x, y) in rect, at eros[(y - y0) * stride + (x - x0)] and times[(y - y0) * tstride + (x - x0)].
// PUCK reads only views, so it runs the same on the live surface and on a snapshot copy.
#include <cstdint>
#include <limits>

namespace imacatch::perception {

inline constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::min() / 4;

struct PixelRect {
  int x0 = 0, y0 = 0, w = 0, h = 0;
  bool contains(int x, int y) const noexcept { return x >= x0 && y >= y0 && x < x0 + w && y < y0 + h; }
};

struct SurfaceView {
  const float* eros = nullptr;
  const std::int64_t* times = nullptr;
  std::ptrdiff_t stride = 0;   // floats between rows of eros
  std::ptrdiff_t tstride = 0;  // int64 between rows of times
  PixelRect rect;              // pixels covered
  int sensor_width = 0, sensor_height = 0;
  std::int64_t t_now = 0;            // time of the newest event in the surface
  std::int64_t t_recent_global = kNever;  // time of the n-th most recent event (PuckSettings::detect_events)

  float value(int x, int y) const noexcept { return eros[(y - rect.y0) * stride + (x - rect.x0)]; }
  std::int64_t time(int x, int y) const noexcept { return times[(y - rect.y0) * tstride + (x - rect.x0)]; }
};

}  // namespace imacatch::perception
