// Confidence: support x enough inliers x precision for a sun estimate, and
// sky-only estimates on the same scale.
#include "estimate/confidence.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless::estimate_detail {
namespace {

TEST(Confidence, FullSupportManyInliersAndNoUncertaintyIsOne) {
  EXPECT_DOUBLE_EQ(estimate_confidence(1.0, 400, 100, 0.0), 1.0);
}

TEST(Confidence, FewInliersScaleItDown) {
  // 100 of the 4 x 50 = 200 inliers that count as enough.
  EXPECT_DOUBLE_EQ(estimate_confidence(1.0, 100, 50, 0.0), 0.5);
  EXPECT_DOUBLE_EQ(estimate_confidence(1.0, 1000, 50, 0.0), 1.0);  // capped
}

TEST(Confidence, DistinctCellsCountEachCellOnce) {
  std::vector<Sample> s(6);
  const int cells[] = {7, 3, 7, 7, 12, 3};
  std::vector<const Sample*> v;
  for (int i = 0; i < 6; ++i) s[i].cell = cells[i], v.push_back(&s[i]);
  EXPECT_EQ(distinct_cells(v), 3u);
  EXPECT_EQ(distinct_cells({}), 0u);
}

TEST(Confidence, RelativeSigmaAtTheScaleGivesOneOverE) {
  EXPECT_NEAR(estimate_confidence(1.0, 400, 100, kConfidenceSigmaScale), std::exp(-1.0), 1e-12);
}

TEST(Confidence, ScalesWithSupport) { EXPECT_DOUBLE_EQ(estimate_confidence(0.4, 400, 100, 0.0), 0.4); }

TEST(Confidence, FallsMonotonicallyWithTheRelativeSigma) {
  double last = 2;
  for (double rel : {0.0, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 3.0}) {
    const double c = estimate_confidence(0.8, 400, 100, rel);
    EXPECT_LT(c, last) << rel;
    EXPECT_GE(c, 0.0);
    last = c;
  }
  EXPECT_EQ(estimate_confidence(0.8, 400, 100, INFINITY), 0.0);
}

TEST(Confidence, RelativeSigmaIsTheChannelsMeanOfSigmaOverK) {
  EXPECT_NEAR(relative_sigma({2, 4, 1}, {0.2, 0.8, 0.3}), (0.1 + 0.2 + 0.3) / 3, 1e-12);
  EXPECT_TRUE(std::isinf(relative_sigma({2, 0, 1}, {0.2, 0.8, 0.3})));   // k = 0
  EXPECT_TRUE(std::isinf(relative_sigma({2, 4, 1}, {0.2, NAN, 0.3})));   // no sigma
  EXPECT_TRUE(std::isinf(relative_sigma({2, 4, 1}, {0.2, -0.1, 0.3})));  // not a sigma
}

TEST(Confidence, NoEvidenceYetRanksBelowAGoodSunFit) {
  // A sun known to 15 %, with typical support (0.7) and enough inliers.
  const double good_sun = estimate_confidence(0.7, 400, 100, 0.15);
  EXPECT_GT(good_sun, sky_only_confidence(SunPresence::Unknown, true));
  // A decided "no sun" is an estimate of its own: above "unknown".
  EXPECT_GT(sky_only_confidence(SunPresence::Absent, true), sky_only_confidence(SunPresence::Unknown, true));
  // A level held instead of measured halves it.
  EXPECT_DOUBLE_EQ(sky_only_confidence(SunPresence::Absent, false),
                   0.5 * sky_only_confidence(SunPresence::Absent, true));
}

}  // namespace
}  // namespace probeless::estimate_detail
