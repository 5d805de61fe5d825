#pragma once
// A small RGB image with PNG output (libpng), for the EROS surface with a track drawn on it.
#include "imacatch/perception/eros.hpp"

#include <cstdint>
#include <filesystem>
#include <vector>

namespace imacatch::perception {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, 3 bytes per pixel
  RgbImage(int w, int h) : width(w), height(h), rgb(static_cast<std::size_t>(w) * h * 3, 0) {}
  void set(int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b) noexcept;
  void line(double x0, double y0, double x1, double y1, std::uint8_t r, std::uint8_t g, std::uint8_t b) noexcept;
  void circle(double cx, double cy, double radius, std::uint8_t r, std::uint8_t g, std::uint8_t b) noexcept;
};

// EROS as grey levels (0 -> black, 1 -> white).
RgbImage eros_image(const Eros& eros);
// Throws std::runtime_error naming the path on failure.
void write_png(const std::filesystem::path& path, const RgbImage& image);

}  // namespace imacatch::perception
