// The PUCK ring template: a lit ring scores 1, a flat surface 0, and the run (prefix-sum) form
// equals the sparse dot product.
#include "imacatch/perception/ring_template.hpp"

#include <gtest/gtest.h>

#include <cmath>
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
