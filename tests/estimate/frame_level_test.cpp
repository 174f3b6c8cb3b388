// The level of a frame's sun estimate: the lines' or the albedo prior's.
#include "estimate/frame_level.hpp"
#include "frame_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless::estimate_detail {
namespace {

using test::FrameFixture;
using test::SyntheticLight;
using test::SyntheticOptions;

TEST(FrameLevel, FreeLinesPublishTheirOwnLevel) {
  FrameFixture f(SyntheticLight{}, SyntheticOptions{});
  Attempt chosen;
  chosen.lines = true;
  SkyFit sky;
  sky.best.params.log_s = {std::log(0.5), std::log(0.6), std::log(0.7)};
  std::array<double, 3> S{};
  std::string why;
  ASSERT_TRUE(level_of(f.context(), chosen, sky, S, why));
  EXPECT_NEAR(S[0], 0.5, 1e-12);
  EXPECT_NEAR(S[2], 0.7, 1e-12);
  EXPECT_NE(why.find("indirect-light lines"), std::string::npos);
}

TEST(FrameLevel, TheAlbedoPriorGivesTheTrueSkyWhenTheGroundHasIt) {
  const SyntheticLight light;
  SyntheticOptions o;
  o.albedo_lo = o.albedo_hi = 0.25;  // = the prior
  FrameFixture f(light, o);
  const FrameContext ctx = f.context();
  Attempt chosen;
  chosen.inliers = f.candidates;
  SkyFit sky;
  sky.best.params.indirect = false;
  for (int c = 0; c < 3; ++c) sky.best.params.log_k[c] = std::log(light.k[c]);
  std::array<double, 3> S{};
  std::string why;
  ASSERT_TRUE(level_of(ctx, chosen, sky, S, why));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(S[c] / light.sky[c], 1.0, 0.02) << c;
  EXPECT_NE(why.find("albedo prior 0.25"), std::string::npos) << why;
  // Twice the albedo: half the level.
  f.cfg.albedo_prior = 0.5;
  ASSERT_TRUE(level_of(ctx, chosen, sky, S, why));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(S[c] / light.sky[c], 0.5, 0.01) << c;
}

TEST(FrameLevel, NoInliersIsNoLevel) {
  FrameFixture f(SyntheticLight{}, SyntheticOptions{});
  Attempt chosen;  // no inliers
  SkyFit sky;
  std::array<double, 3> S{};
  std::string why;
  EXPECT_FALSE(level_of(f.context(), chosen, sky, S, why));
}

}  // namespace
}  // namespace probeless::estimate_detail
