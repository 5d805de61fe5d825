// Ring template of PUCK (positive ring, negative inside and outside).
#include "imacatch/perception/ring_template.hpp"

#include <algorithm>
#include <cmath>

namespace imacatch::perception {

namespace {
int extent_for(double r, double w) { return static_cast<int>(std::ceil(r + 1.5 * w)) + 1; }
}  // namespace

RingTemplate::RingTemplate(double max_radius) {
  const double w = std::max(2.0, max_radius / 4.0);
  const int e = extent_for(max_radius, w);
  capacity_ = static_cast<std::size_t>((2 * e + 1) * (2 * e + 1));
  offsets_.resize(capacity_);
  weights_.resize(capacity_);
  run_capacity_ = static_cast<std::size_t>(2 * e + 1) * 8;
  run_begin_.resize(run_capacity_);
  run_end_.resize(run_capacity_);
  for (int p = 0; p < 2; ++p) {
    plane_begin_[p].resize(run_capacity_);
    plane_end_[p].resize(run_capacity_);
  }
  run_w_.resize(run_capacity_);
  class_.resize(capacity_);
  // hypot(dx, dy) for |dx|, |dy| <= e, computed once (build() only compares).
  distance_side_ = e + 1;
  distance_.resize(static_cast<std::size_t>(distance_side_) * distance_side_);
  quadrant_.resize(distance_.size());
  for (int dy = 0; dy <= e; ++dy)
    for (int dx = 0; dx <= e; ++dx)
      distance_[static_cast<std::size_t>(dy * distance_side_ + dx)] = std::hypot(static_cast<double>(dx), static_cast<double>(dy));
}

void RingTemplate::build(double r, double w, std::ptrdiff_t stride, std::ptrdiff_t prefix_stride) noexcept {
  if (built_ && r == radius_ && w == width_ && stride == stride_ && prefix_stride == prefix_stride_) return;
  built_ = true;
  radius_ = r;
  width_ = w;
  stride_ = stride;
  prefix_stride_ = prefix_stride;
  extent_ = extent_for(r, w);
  // Keep the extent within the reserved capacity.
  while (static_cast<std::size_t>((2 * extent_ + 1) * (2 * extent_ + 1)) > capacity_ && extent_ > 1) --extent_;
  const int side = 2 * extent_ + 1;
  const double h = 0.5 * w;
  // The class depends on |dx|, |dy| only: one quadrant, then mirrored; a quadrant cell stands for
  // 1 (the centre), 2 (on an axis) or 4 cells.
  std::size_t counts[4] = {0, 0, 0, 0};
  const int qs = extent_ + 1;
  for (int ady = 0; ady <= extent_; ++ady)
    for (int adx = 0; adx <= extent_; ++adx) {
      const double d = distance_[static_cast<std::size_t>(ady * distance_side_ + adx)];
      const std::uint8_t c = std::abs(d - r) <= h ? 1 : (d < r - h && d >= r - 3.0 * h) ? 2 : (d > r + h && d <= r + 3.0 * h) ? 3 : 0;
      quadrant_[static_cast<std::size_t>(ady * qs + adx)] = c;
      counts[c] += static_cast<std::size_t>((ady ? 2 : 1) * (adx ? 2 : 1));
    }
  for (int dy = -extent_; dy <= extent_; ++dy) {
    const std::uint8_t* q = quadrant_.data() + std::abs(dy) * qs;
    std::uint8_t* row = class_.data() + static_cast<std::size_t>((dy + extent_) * side + extent_);
    for (int dx = -extent_; dx <= extent_; ++dx) row[dx] = q[std::abs(dx)];
  }
  auto cls = [&](int dx, int dy) { return class_[static_cast<std::size_t>((dy + extent_) * side + dx + extent_)]; };
  const std::size_t npos = counts[1], nin = counts[2], nout = counts[3];
  const float wp = npos ? 1.0f / static_cast<float>(npos) : 0.0f;
  const float win = nin ? (nout ? -0.5f : -1.0f) / static_cast<float>(nin) : 0.0f;
  const float wout = nout ? (nin ? -0.5f : -1.0f) / static_cast<float>(nout) : 0.0f;
  // Entries ring first, then inside, then outside, each in row order: one pass, a cursor per class.
  std::size_t next[4] = {0, 0, npos, npos + nin};
  const float wc[4] = {0.0f, wp, win, wout};
  const std::uint8_t* cell = class_.data();
  for (int dy = -extent_; dy <= extent_; ++dy)
    for (int dx = -extent_; dx <= extent_; ++dx, ++cell) {
      if (*cell == 0) continue;
      const std::size_t k = next[*cell]++;
      offsets_[k] = dy * stride + dx;
      weights_[k] = wc[*cell];
    }
  const std::size_t k = npos + nin + nout;
  size_ = k;
  positives_ = std::min(npos, k);
  norm2_ = 0.0;
  for (std::size_t i = 0; i < k; ++i) norm2_ += static_cast<double>(weights_[i]) * weights_[i];
  if (!(norm2_ > 0.0)) norm2_ = 1.0;
  // Runs of equal class along each row (for the prefix-sum form).
  runs_ = 0;
  if (prefix_stride <= 0) return;
  for (int dy = -extent_; dy <= extent_; ++dy) {
    int dx = -extent_;
    while (dx <= extent_) {
      const int c = cls(dx, dy);
      int end = dx + 1;
      while (end <= extent_ && cls(end, dy) == c) ++end;
      if (c != 0) {
        if (runs_ >= run_capacity_) {  // cannot happen for rings (<= 6 runs a row); stay correct
          runs_ = 0;
          return;
        }
        run_begin_[runs_] = dy * prefix_stride + dx;
        run_end_[runs_] = dy * prefix_stride + end;
        // Column cx + c of P, for a centre of parity p: plane row 2 dy + ((c + p) & 1), index
        // (c + p) >> 1 past the centre's (cx - p) / 2.
        const std::ptrdiff_t ps2 = plane_stride(prefix_stride);
        for (int p = 0; p < 2; ++p) {
          auto at = [&](int col) { return (2 * dy + ((col + p) & 1)) * ps2 + ((col + p) >> 1); };
          plane_begin_[p][runs_] = at(dx);
          plane_end_[p][runs_] = at(end);
        }
        run_w_[runs_] = wc[c];
        ++runs_;
      }
      dx = end;
    }
  }
}

}  // namespace imacatch::perception
