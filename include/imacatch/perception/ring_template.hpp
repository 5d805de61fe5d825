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
  // The scores at center + i for i in [0, n): each the same sum in the same order as score() /
  // score_runs() at that centre, run over all n at once per template entry (the compiler
  // vectorises the inner loop; the results are bit-identical).
  void score_span(const float* center, int n, float* out) const noexcept {
    std::fill_n(out, n, 0.0f);
    for (std::size_t k = 0; k < size_; ++k) {
      const float w = weights_[k];
      const float* c = center + offsets_[k];
      for (int i = 0; i < n; ++i) out[i] += w * c[i];
    }
  }
  void score_runs_span(const float* center, int n, float* out) const noexcept {
    std::fill_n(out, n, 0.0f);
    for (std::size_t k = 0; k < runs_; ++k) {
      const float w = run_w_[k];
      const float *e = center + run_end_[k], *b = center + run_begin_[k];
      for (int i = 0; i < n; ++i) out[i] += w * (e[i] - b[i]);
    }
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
  std::vector<std::ptrdiff_t> offsets_;
  std::vector<float> weights_;
  std::vector<std::ptrdiff_t> run_begin_, run_end_;
  std::vector<float> run_w_;
  std::vector<std::uint8_t> class_;  // scratch of build(): 0 none, 1 ring, 2 inside, 3 outside
  std::vector<double> distance_;     // hypot(dx, dy) for 0 <= dx, dy < distance_side_
  int distance_side_ = 0;
  std::ptrdiff_t stride_ = 0, prefix_stride_ = 0;
  bool built_ = false;
  std::size_t size_ = 0, positives_ = 0, capacity_ = 0, runs_ = 0, run_capacity_ = 0;
  int extent_ = 0;
  double radius_ = 0.0, width_ = 0.0, norm2_ = 1.0;
};

}  // namespace imacatch::perception
