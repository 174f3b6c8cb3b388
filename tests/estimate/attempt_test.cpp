// Vote attempts on synthetic evidence of a known light: the peak, its
// inliers, the refined k, and G held at a fixed level.
#include "estimate/attempt.hpp"
#include "frame_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless::estimate_detail {
namespace {

using test::FrameFixture;
using test::SyntheticLight;
using test::SyntheticOptions;

TEST(Attempt, StrideSubsampleKeepsEveryNthAndAllWhenFew) {
  std::vector<Sample> s(10);
  std::vector<const Sample*> v;
  for (Sample& x : s) v.push_back(&x);
  std::vector<const Sample*> out;
  stride_subsample(v, 4, out);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[0], &s[0]);
  EXPECT_EQ(out[1], &s[2]);  // step 2.5: indices 0, 2, 5, 7
  EXPECT_EQ(out[2], &s[5]);
  EXPECT_EQ(out[3], &s[7]);
  stride_subsample(v, 20, out);
  EXPECT_EQ(out.size(), 10u);
}

TEST(Attempt, WeightIsTheSumOfTemporalWeights) {
  std::vector<Sample> s(3);
  s[0].weight = 0.5, s[1].weight = 0.25, s[2].weight = 1;
  EXPECT_DOUBLE_EQ(weight_of({&s[0], &s[1], &s[2]}), 1.75);
  EXPECT_DOUBLE_EQ(weight_of({}), 0.0);
}

TEST(Attempt, RatioVoteRecoversKOfAUniformSky) {
  const SyntheticLight light;
  FrameFixture f(light, SyntheticOptions{});
  const FrameContext ctx = f.context();
  const Attempt a = vote_attempt(ctx, false);
  ASSERT_TRUE(a.ok) << a.why;
  EXPECT_FALSE(a.lines);
  EXPECT_GT(a.support, 0.9);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(std::exp(a.uni.params.log_k[c]) / light.k[c], 1.0, 0.02) << c;
  // The tolerance is within its configured bounds.
  EXPECT_GE(a.tol, f.cfg.inlier_log_tol);
  EXPECT_LE(a.tol, f.cfg.max_inlier_log_tol);
}

TEST(Attempt, UnrefinedAttemptIsThePeakToABin) {
  const SyntheticLight light;
  FrameFixture f(light, SyntheticOptions{});
  const Attempt a = vote_attempt(f.context(), false, false);
  ASSERT_TRUE(a.ok);
  EXPECT_FALSE(a.uni.ok);  // not refined
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(a.peak.log_k[c], std::log(light.k[c]), 1.5 * f.window.k_axis().width()) << c;
}

TEST(Attempt, AnEmptyWindowHasNoPeak) {
  SyntheticOptions o;
  o.count = 0;
  FrameFixture f(SyntheticLight{}, o);
  const Attempt a = vote_attempt(f.context(), false);
  EXPECT_FALSE(a.ok);
  EXPECT_EQ(a.why, "no vote peak");
}

TEST(Attempt, InliersExcludeSamplesOfAnotherLight) {
  SyntheticLight light;
  FrameFixture f(light, SyntheticOptions{});
  const FrameContext ctx = f.context();
  ModelParams wrong;
  wrong.indirect = false;
  for (int c = 0; c < 3; ++c) wrong.log_k[c] = std::log(4 * light.k[c]);
  EXPECT_TRUE(inliers_of(ctx, wrong, LightModel::SunUniformSky, f.cfg.inlier_log_tol).empty());
  ModelParams right = wrong;
  for (int c = 0; c < 3; ++c) right.log_k[c] = std::log(light.k[c]);
  EXPECT_GT(inliers_of(ctx, right, LightModel::SunUniformSky, 0.1).size(), 0.95 * f.candidates.size());
}

TEST(Attempt, FixedLevelWithTheTrueAlbedoRecoversK) {
  // G in the pixels and reported; every surface of albedo 0.25 = the prior,
  // so the prior's level is the true one and k with G at it is the truth.
  const SyntheticLight light;
  SyntheticOptions o;
  o.indirect = true;
  o.albedo_lo = o.albedo_hi = 0.25;
  EstimatorConfig cfg;
  cfg.white_balance = false;
  FrameFixture f(light, o, cfg);
  const FrameContext ctx = f.context();
  const Attempt ratio = vote_attempt(ctx, false, false);
  ASSERT_TRUE(ratio.ok);
  const Attempt a = fixed_level_attempt(ctx, ratio, 0.25);
  ASSERT_TRUE(a.ok) << a.why;
  EXPECT_TRUE(a.fixed_level);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(std::exp(a.uni.params.log_k[c]) / light.k[c], 1.0, 0.03) << c;
    EXPECT_NEAR(std::exp(a.uni.params.log_s[c]) / light.sky[c], 1.0, 0.03) << c;
  }
  // The prior level of the inliers at the true k is the true sky.
  ModelParams truth = a.uni.params;
  for (int c = 0; c < 3; ++c) truth.log_k[c] = std::log(light.k[c]);
  const auto log_s = prior_log_level(ctx, a.inliers, truth, 0.25);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(std::exp(log_s[c]) / light.sky[c], 1.0, 0.02) << c;
}

}  // namespace
}  // namespace probeless::estimate_detail
