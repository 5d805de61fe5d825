// Real-time shape: GmrStiffness::stiffness (the 1 kHz call) allocates nothing.
#include "alloc_counter.hpp"
#include "imacatch/learning/stiffness_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace imacatch::learning {
namespace {

TEST(LearningAllocations, GmrStiffnessAllocatesNothing) {
  const LearnedStiffnessModel model = load_stiffness_model(IMACATCH_MODEL_DIR "/stiffness_gmr.json");
  GmrStiffness eval(model);
  Eigen::Matrix3d K;
  double sink = 0.0;
  eval.stiffness(0.0, K);  // warm-up
  imacatch::test::AllocationScope scope;
  for (int k = 0; k <= 2000; ++k) {
    const double x = -0.05 + 0.4 * k / 2000.0;  // includes clamped inputs on both sides
    eval.stiffness(x, K);
    sink += K(2, 2);
  }
  eval.stiffness(std::nan(""), K);
  sink += K(2, 2);
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace imacatch::learning
