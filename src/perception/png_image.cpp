// RGB drawing helpers and PNG writing through libpng.
#include "imacatch/perception/png_image.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <cstdio>
#include <stdexcept>

namespace imacatch::perception {

void RgbImage::set(int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b) noexcept {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  std::uint8_t* p = rgb.data() + (static_cast<std::size_t>(y) * width + x) * 3;
  p[0] = r;
  p[1] = g;
  p[2] = b;
}

void RgbImage::line(double x0, double y0, double x1, double y1, std::uint8_t r, std::uint8_t g, std::uint8_t b) noexcept {
  const int n = static_cast<int>(std::ceil(std::max(std::abs(x1 - x0), std::abs(y1 - y0)))) + 1;
  if (n > 100000) return;
  for (int i = 0; i <= n; ++i) {
    const double a = static_cast<double>(i) / n;
    set(static_cast<int>(std::lround(x0 + a * (x1 - x0))), static_cast<int>(std::lround(y0 + a * (y1 - y0))), r, g, b);
  }
}

void RgbImage::circle(double cx, double cy, double radius, std::uint8_t r, std::uint8_t g, std::uint8_t b) noexcept {
  const int n = std::max(16, static_cast<int>(8 * radius));
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * i / n;
    set(static_cast<int>(std::lround(cx + radius * std::cos(a))), static_cast<int>(std::lround(cy + radius * std::sin(a))), r, g, b);
  }
}

RgbImage eros_image(const Eros& eros) {
  RgbImage img(eros.width(), eros.height());
  for (int y = 0; y < eros.height(); ++y)
    for (int x = 0; x < eros.width(); ++x) {
      const auto v = static_cast<std::uint8_t>(std::lround(std::clamp(eros.at(x, y), 0.0f, 1.0f) * 255.0f));
      img.set(x, y, v, v, v);
    }
  return img;
}

void write_png(const std::filesystem::path& path, const RgbImage& image) {
  std::FILE* f = std::fopen(path.string().c_str(), "wb");
  if (!f) throw std::runtime_error(path.string() + ": cannot open for writing");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    throw std::runtime_error(path.string() + ": PNG write failed");
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width), static_cast<png_uint_32>(image.height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y)
    png_write_row(png, const_cast<png_bytep>(image.rgb.data() + static_cast<std::size_t>(y) * image.width * 3));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(f) != 0) throw std::runtime_error(path.string() + ": PNG write failed");
}

}  // namespace imacatch::perception
