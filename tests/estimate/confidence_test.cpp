// Confidence of a sun estimate: support x enough inliers x precision.
#include "estimate/confidence.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless::estimate_detail {
namespace {

TEST(Confidence, FullSupportManyInliersAndNoUncertaintyIsOne) {
  EXPECT_DOUBLE_EQ(estimate_confidence(1.0, 400, 100, {0, 0, 0}), 1.0);
}

TEST(Confidence, FewInliersScaleItDown) {
  // 100 of the 4 x 50 = 200 inliers that count as enough.
  EXPECT_DOUBLE_EQ(estimate_confidence(1.0, 100, 50, {0, 0, 0}), 0.5);
  EXPECT_DOUBLE_EQ(estimate_confidence(1.0, 1000, 50, {0, 0, 0}), 1.0);  // capped
}

TEST(Confidence, AFivePercentMeanSigmaGivesOneOverE) {
  EXPECT_NEAR(estimate_confidence(1.0, 400, 100, {0.03, 0.05, 0.07}), std::exp(-1.0), 1e-12);
}

TEST(Confidence, ScalesWithSupport) { EXPECT_DOUBLE_EQ(estimate_confidence(0.4, 400, 100, {0, 0, 0}), 0.4); }

}  // namespace
}  // namespace probeless::estimate_detail
