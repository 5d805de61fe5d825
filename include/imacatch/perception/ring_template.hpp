#pragma once
// The PUCK object template for a ball: a positive ring of the ball's projected radius r and
// width w, with negative rings just inside and just outside (r -+ w); positive weights sum to 1,
// negative to -1, so a fully lit ring on an empty surround scores 1 and flat regions score 0.
// Offsets are precomputed for one image stride; score() is a sparse dot product. For large
// radii the same sum is cheaper over runs of equal weight along rows: with a row prefix-sum image
// P (P[y][x] = sum of row y before x, rows `prefix_stride` apart), score_runs() adds
// w * (P[y][x1] - P[y][x0]) per run; use_runs() says when that is cheaper.
// build() classifies each cell once (one distance per cell) and returns at once when called
// again with the template it holds (the tracker rebuilds after each radius check and detection).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace imacatch::perception {

class RingTemplate {
public:
  // Reserves room for radii up to max_radius (so that later build() calls do not allocate).
  explicit RingTemplate(double max_radius = 48.0);
  static constexpr int kSpanSlack = 8 * 2 + 4;  // of score_span / score_runs_span
  // Builds the template for radius r (> 0) and width w (> 0) for rows `stride` floats apart.
  // Sub-sampled images: pass r and w in the sub-sampled pixels.
  void build(double r, double w, std::ptrdiff_t stride, std::ptrdiff_t prefix_stride = 0) noexcept;
  // Dot product with the image at `center` (the image must extend extent() around it).
  float score(const float* center) const noexcept {
    float s = 0.0f;
    for (std::size_t k = 0; k < size_; ++k) s += weights_[k] * center[offsets_[k]];
    return s;
  }
  // Same sum through the row prefix sums; `center` points at P[cy][cx].
  float score_runs(const float* center) const noexcept {
    float s = 0.0f;
    for (std::size_t k = 0; k < runs_; ++k) s += run_w_[k] * (center[run_end_[k]] - center[run_begin_[k]]);
    return s;
  }
  // The scores at center + Step * i for i in [0, n) (Step 1 or 2), each the same sum in the same
  // order as score() / score_runs() at that centre (bit-identical), up to 16 centres at a time in
  // registers. Reads up to kSpanSlack floats past the last centre's entries (the image buffer
  // must extend that far).
  template <int Step = 1>
  void score_span(const float* center, int n, float* out) const noexcept {
    span_scores<Step>(n, out, size_, [&](std::size_t k, int i) noexcept {
      return Term{weights_[k], center + offsets_[k] + Step * i, nullptr};
    });
  }
  template <int Step = 1>
  void score_runs_span(const float* center, int n, float* out) const noexcept {
    span_scores<Step>(n, out, runs_, [&](std::size_t k, int i) noexcept {
      return Term{run_w_[k], center + run_end_[k] + Step * i, center + run_begin_[k] + Step * i};
    });
  }
  // The prefix-sum image split by column parity, for the stride-2 centres of the tracker's grid:
  // plane row 2 y holds P[y][0], P[y][2], ..., row 2 y + 1 holds P[y][1], P[y][3], ..., each row
  // plane_stride(prefix_stride) floats. score_runs_planes gives score_runs_span<2>'s values (the
  // same sums in the same order) at centres (cx + 2 i, cy), reading consecutive floats.
  static std::ptrdiff_t plane_stride(std::ptrdiff_t prefix_stride) noexcept { return (prefix_stride + 1) / 2; }
  void score_runs_planes(const float* planes, int cx, int cy, int n, float* out) const noexcept {
    const int p = cx & 1;
    const float* base = planes + 2 * cy * plane_stride(prefix_stride_) + (cx - p) / 2;
    const std::ptrdiff_t* e = plane_end_[p].data();
    const std::ptrdiff_t* b = plane_begin_[p].data();
    span_scores<1>(n, out, runs_, [&](std::size_t k, int i) noexcept {
      return Term{run_w_[k], base + e[k] + i, base + b[k] + i};
    });
  }
  bool use_runs() const noexcept { return runs_ > 0 && 3 * runs_ < size_; }
  int extent() const noexcept { return extent_; }
  double norm2() const noexcept { return norm2_; }  // sum of squared weights
  double radius() const noexcept { return radius_; }
  double width() const noexcept { return width_; }
  std::size_t size() const noexcept { return size_; }
  std::size_t positive_count() const noexcept { return positives_; }  // entries [0, positive_count()) are the ring
  std::ptrdiff_t offset(std::size_t k) const noexcept { return offsets_[k]; }

private:
  // Entry k of a template at centre i of a span: weight * (*a - *b), or weight * *a without b.
  struct Term {
    float w;
    const float *a, *b;
  };
  using Lanes = float __attribute__((vector_size(16)));
  template <int Step>
  static Lanes load(const float* p) noexcept {  // p[0], p[Step], p[2 Step], p[3 Step]
    Lanes lo;
    __builtin_memcpy(&lo, p, sizeof lo);
    if constexpr (Step == 1) {
      return lo;
    } else {
      static_assert(Step == 2);
      Lanes hi;
      __builtin_memcpy(&hi, p + 4, sizeof hi);
      return __builtin_shufflevector(lo, hi, 0, 2, 4, 6);
    }
  }
  // Blocks of 4 centres, computed whole and stored in part.
  template <int Step, int Blocks, class TermAt>
  static void block_scores(int i, int count, float* out, std::size_t entries, TermAt term) noexcept {
    Lanes acc[Blocks] = {};
    for (std::size_t k = 0; k < entries; ++k) {
      const Term t = term(k, i);
      for (int j = 0; j < Blocks; ++j)
        acc[j] += t.b ? t.w * (load<Step>(t.a + 4 * Step * j) - load<Step>(t.b + 4 * Step * j))
                      : t.w * load<Step>(t.a + 4 * Step * j);
    }
    float block[4 * Blocks];
    __builtin_memcpy(block, acc, sizeof acc);
    std::copy_n(block, std::min(4 * Blocks, count), out + i);
  }
  // Up to 16 centres a pass: each block's sum is a dependency chain, so more blocks in flight
  // hide the latency of the adds (a tracker's row of candidates takes one pass).
  template <int Step, class TermAt>
  static void span_scores(int n, float* out, std::size_t entries, TermAt term) noexcept {
    for (int i = 0; i < n; i += 16) {
      if (n - i > 12) block_scores<Step, 4>(i, n - i, out, entries, term);
      else if (n - i > 8) block_scores<Step, 3>(i, n - i, out, entries, term);
      else if (n - i > 4) block_scores<Step, 2>(i, n - i, out, entries, term);
      else block_scores<Step, 1>(i, n - i, out, entries, term);
    }
  }

  std::vector<std::ptrdiff_t> offsets_;
  std::vector<float> weights_;
  std::vector<std::ptrdiff_t> run_begin_, run_end_;
  std::vector<std::ptrdiff_t> plane_begin_[2], plane_end_[2];  // run offsets in the planes, by centre parity
  std::vector<float> run_w_;
  std::vector<std::uint8_t> class_;  // scratch of build(): 0 none, 1 ring, 2 inside, 3 outside
  std::vector<double> distance_;     // hypot(dx, dy) for 0 <= dx, dy < distance_side_
  std::vector<std::uint8_t> quadrant_;  // scratch of build(): the classes for dx, dy >= 0
  int distance_side_ = 0;
  std::ptrdiff_t stride_ = 0, prefix_stride_ = 0;
  bool built_ = false;
  std::size_t size_ = 0, positives_ = 0, capacity_ = 0, runs_ = 0, run_capacity_ = 0;
  int extent_ = 0;
  double radius_ = 0.0, width_ = 0.0, norm2_ = 1.0;
};

}  // namespace imacatch::perception
