// The choice between the ratio vote, the lines and G at a fixed level.
#include "estimate/attempt_choice.hpp"
#include "frame_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless::estimate_detail {
namespace {

using test::FrameFixture;
using test::SyntheticLight;
using test::SyntheticOptions;

TEST(AttemptChoice, BicWeightIsTheMixtureShare) {
  EXPECT_DOUBLE_EQ(bic_weight(10, 10), 0.5);
  EXPECT_NEAR(bic_weight(0, 2 * std::log(3.0)), 0.75, 1e-12);  // e^(-0/2) : e^(-ln 3) = 3 : 1
  EXPECT_GT(bic_weight(-1000, 0), 1 - 1e-12);                  // clamped, finite
  EXPECT_LT(bic_weight(1000, 0), 1e-12);
}

TEST(AttemptChoice, SceneAlbedoHedgesWithThePriorWhileFresh) {
  EstimatorConfig cfg;
  SceneAlbedo scene;
  const TimePoint t0{};
  EXPECT_DOUBLE_EQ(scene.at(t0, cfg), cfg.albedo_prior);
  scene.have = true;
  scene.value = 4 * cfg.albedo_prior;
  scene.t = t0;
  EXPECT_NEAR(scene.at(t0, cfg), 2 * cfg.albedo_prior, 1e-12);  // the geometric mean
  const TimePoint late = t0 + std::chrono::duration_cast<TimePoint::duration>(
                                  std::chrono::duration<double>(cfg.scene_albedo_hold_s + 1));
  EXPECT_DOUBLE_EQ(scene.at(late, cfg), cfg.albedo_prior);
}

TEST(AttemptChoice, WithoutLinesTheRatioVoteIsChosen) {
  const SyntheticLight light;
  FrameFixture f(light, SyntheticOptions{});
  SceneAlbedo scene;
  const AttemptChoice ch = choose_attempt(f.context(), false, scene);
  ASSERT_TRUE(ch.chosen.ok);
  EXPECT_FALSE(ch.chosen.lines);
  EXPECT_FALSE(scene.have);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(std::exp(ch.chosen.uni.params.log_k[c]) / light.k[c], 1, 0.02);
}

TEST(AttemptChoice, TrustedLinesAreChosenAndMeasureTheSceneAlbedo) {
  const SyntheticLight light;
  SyntheticOptions o;
  o.indirect = true;
  o.indirect_fraction = 0.3;
  FrameFixture f(light, o);
  SceneAlbedo scene;
  const AttemptChoice ch = choose_attempt(f.context(), true, scene);
  ASSERT_TRUE(ch.chosen.ok) << ch.chosen.why;
  EXPECT_TRUE(ch.chosen.lines) << ch.note;
  EXPECT_NE(ch.note.find("G supported"), std::string::npos) << ch.note;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(std::exp(ch.chosen.uni.params.log_k[c]) / light.k[c], 1, 0.05) << c;
  ASSERT_TRUE(scene.have);
  EXPECT_GT(scene.value, o.albedo_lo);  // the median albedo of the lit surfaces
  EXPECT_LT(scene.value, o.albedo_hi);
}

TEST(AttemptChoice, PhantomGDoesNotEarnItsPlace) {
  // G reported but not in the pixels: the ratio model (G ignored) fits better.
  const SyntheticLight light;
  SyntheticOptions o;
  o.phantom_indirect = true;
  o.indirect_fraction = 0.3;
  FrameFixture f(light, o);
  SceneAlbedo scene;
  const AttemptChoice ch = choose_attempt(f.context(), true, scene);
  ASSERT_TRUE(ch.chosen.ok);
  EXPECT_FALSE(ch.chosen.lines) << ch.note;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(std::exp(ch.chosen.uni.params.log_k[c]) / light.k[c], 1, 0.03) << c;
}

TEST(AttemptChoice, DoubtNamesAMissingPeak) {
  Attempt ln, ratio;
  ln.why = "no vote peak";
  double albedo = 0;
  const std::string d = indirect_doubt(EstimatorConfig{}, ln, ratio, albedo);
  EXPECT_NE(d.find("no consistent peak (no vote peak)"), std::string::npos);
  EXPECT_TRUE(std::isnan(albedo));
}

}  // namespace
}  // namespace probeless::estimate_detail
