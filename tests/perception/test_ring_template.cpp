// The PUCK ring template: a lit ring scores 1, a flat surface 0, and the run (prefix-sum) form
// equals the sparse dot product.
#include "imacatch/perception/ring_template.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

namespace ip = imacatch::perception;

TEST(RingTemplate, LitRingScoresOneFlatScoresZero) {
  const int W = 128;
  for (double r : {3.0, 6.5, 12.0, 25.0}) {
    const double w = std::max(2.0, r / 4);
    ip::RingTemplate t(40.0);
    t.build(r, w, W);
    std::vector<float> ring(W * W, 0.0f), flat(W * W, 0.7f);
    for (int y = 0; y < W; ++y)
      for (int x = 0; x < W; ++x)
        if (std::abs(std::hypot(x - 64.0, y - 64.0) - r) <= 0.5 * w) ring[y * W + x] = 1.0f;
    EXPECT_NEAR(t.score(ring.data() + 64 * W + 64), 1.0, 1e-5) << r;
    EXPECT_NEAR(t.score(flat.data() + 64 * W + 64), 0.0, 1e-5) << r;
    EXPECT_LT(t.score(ring.data() + 64 * W + 64 + static_cast<int>(w) + 1), 0.6) << r;
  }
}

TEST(RingTemplate, RunFormEqualsSparseForm) {
  const int W = 160, PS = W + 1;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> img(W * W), pre(W * PS, 0.0f);
  for (auto& v : img) v = u(rng);
  for (int y = 0; y < W; ++y) {
    float acc = 0.0f;
    for (int x = 0; x < W; ++x) pre[y * PS + x + 1] = acc += img[y * W + x];
  }
  for (double r : {4.0, 9.0, 17.0, 30.0}) {
    ip::RingTemplate t(40.0);
    t.build(r, std::max(2.0, r / 4), W, PS);
    for (int c = 70; c < 90; c += 7) {
      const float a = t.score(img.data() + c * W + c);
      const float b = t.score_runs(pre.data() + c * PS + c);
      EXPECT_NEAR(a, b, 2e-4) << r;
    }
  }
}

// The span forms (8 centres per SIMD block, stride 1 or 2) and the parity planes of the prefix
// sums give, at every centre, exactly the serial sums of score() / score_runs().
TEST(RingTemplate, SpanFormsEqualTheSerialSumsBitForBit) {
  const int W = 160, PS = W + 1, slack = ip::RingTemplate::kSpanSlack;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> img(W * W + slack), pre(W * PS + slack, 0.0f);
  for (int k = 0; k < W * W; ++k) img[k] = u(rng) < 0.3f ? u(rng) : 0.0f;
  for (int y = 0; y < W; ++y) {
    float acc = 0.0f;
    for (int x = 0; x < W; ++x) pre[y * PS + x + 1] = acc += img[y * W + x];
  }
  const std::ptrdiff_t ps2 = ip::RingTemplate::plane_stride(PS);
  std::vector<float> planes(2 * W * ps2 + slack, 0.0f);
  for (int y = 0; y < W; ++y)
    for (int x = 0; x < PS; ++x) planes[(2 * y + x % 2) * ps2 + x / 2] = pre[y * PS + x];
  auto same = [](float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  for (double r : {4.0, 9.0, 17.0, 30.0}) {
    ip::RingTemplate t(40.0);
    t.build(r, std::max(2.0, r / 4), W, PS);
    const int n = 13;  // a block of 8 and a tail of 5
    for (int cy : {70, 75})
      for (int cx : {60, 61}) {  // both parities
        float s1[n], s2[n], r2[n], planar[n];
        t.score_span<1>(img.data() + cy * W + cx, n, s1);
        t.score_span<2>(img.data() + cy * W + cx, n, s2);
        t.score_runs_span<2>(pre.data() + cy * PS + cx, n, r2);
        t.score_runs_planes(planes.data(), cx, cy, n, planar);
        for (int i = 0; i < n; ++i) {
          EXPECT_TRUE(same(s1[i], t.score(img.data() + cy * W + cx + i))) << r << " " << i;
          EXPECT_TRUE(same(s2[i], t.score(img.data() + cy * W + cx + 2 * i))) << r << " " << i;
          EXPECT_TRUE(same(r2[i], t.score_runs(pre.data() + cy * PS + cx + 2 * i))) << r << " " << i;
          EXPECT_TRUE(same(planar[i], r2[i])) << r << " " << i;
        }
      }
  }
}
