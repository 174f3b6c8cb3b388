// Screening a frame: the stride over max_votes, the counts per reason, the
// usable samples in input order.
#include "estimate/screening.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless::estimate_detail {
namespace {

// A usable sample under an overhead sun whose lit red value tags its index.
ShadowSample usable_sample(int i) {
  ShadowSample s;
  s.lit = {0.3f + 0.001f * static_cast<float>(i), 0.5f, 0.5f};
  s.shadow = {0.2f, 0.2f, 0.2f};
  s.normal_world = {0, 0, 1};
  return s;
}

TEST(Screening, CountsEverySampleAndKeepsTheUsableInOrder) {
  EstimatorConfig cfg;
  std::vector<ShadowSample> in;
  for (int i = 0; i < 6; ++i) in.push_back(usable_sample(i));
  in[1].lit[0] = NAN;             // non-finite
  in[4].shadow = in[4].lit;       // ratio out of range
  std::vector<Sample> usable(3);  // stale content is cleared
  const ScreenCounts n = screen_samples(in, {0, 0, 1}, 1.0, cfg, usable);
  EXPECT_EQ(n.total, 6);
  EXPECT_EQ(n.used, 4);
  EXPECT_EQ(n.of(Reject::None), 4);
  EXPECT_EQ(n.of(Reject::NonFinite), 1);
  EXPECT_EQ(n.of(Reject::RatioOutOfRange), 1);
  ASSERT_EQ(usable.size(), 4u);
  // Indices 0, 2, 3, 5 in that order: p_lit carries the tag (level 1).
  const int expect[] = {0, 2, 3, 5};
  for (std::size_t j = 0; j < 4; ++j) EXPECT_NEAR(usable[j].p_lit[0], 0.3 + 0.001 * expect[j], 1e-6) << j;
}

TEST(Screening, StridesOverTheWholeFrameBeyondMaxVotes) {
  EstimatorConfig cfg;
  cfg.max_votes = 4;
  std::vector<ShadowSample> in;
  for (int i = 0; i < 10; ++i) in.push_back(usable_sample(i));
  std::vector<Sample> usable;
  const ScreenCounts n = screen_samples(in, {0, 0, 1}, 1.0, cfg, usable);
  EXPECT_EQ(n.total, 10);  // every input sample is seen
  EXPECT_EQ(n.used, 4);    // at most max_votes are screened
  ASSERT_EQ(usable.size(), 4u);
  // A step of 10 / 4 = 2.5: indices 0, 3, 5, 8, spread over the frame.
  const int expect[] = {0, 3, 5, 8};
  for (std::size_t j = 0; j < 4; ++j) EXPECT_NEAR(usable[j].p_lit[0], 0.3 + 0.001 * expect[j], 1e-6) << j;
}

TEST(Screening, AnEmptyFrameHasNoSamples) {
  std::vector<Sample> usable(2);
  const ScreenCounts n = screen_samples({}, {0, 0, 1}, 1.0, EstimatorConfig{}, usable);
  EXPECT_EQ(n.total, 0);
  EXPECT_EQ(n.used, 0);
  EXPECT_TRUE(usable.empty());
}

}  // namespace
}  // namespace probeless::estimate_detail
