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

TEST(AttemptChoice, TheMixtureMeanIsTheBicWeightedMeanOfLogK) {
  // Two fits whose BICs differ by 2 ln 3: weights 3/4 and 1/4.
  const std::array<double, 3> a{std::log(4.0), 1.0, 0.5}, b{std::log(2.0), 1.0, -0.5};
  const double w = bic_weight(100, 100 + 2 * std::log(3.0));
  const LogKMixture m = mix_log_k(a, {0.01, 0.02, 0.0}, b, {0.03, 0.0, 0.0}, w);
  EXPECT_NEAR(m.mean[0], std::log(2.0) + 0.75 * std::log(2.0), 1e-12);  // k = 2 * 2^(3/4)
  EXPECT_NEAR(m.mean[1], 1.0, 1e-12);                                   // the fits agree
  EXPECT_NEAR(m.mean[2], 0.25, 1e-12);
  // w var_a + (1 - w) var_b + w (1 - w) d^2
  EXPECT_NEAR(m.var[0], 0.75 * 0.01 + 0.25 * 0.03 + 0.1875 * std::pow(std::log(2.0), 2), 1e-12);
  EXPECT_NEAR(m.var[1], 0.75 * 0.02, 1e-12);
  EXPECT_NEAR(m.var[2], 0.1875, 1e-12);  // d = 1
  // One fit with all the weight: its own mean and variance, nothing of the other's.
  const LogKMixture only_a = mix_log_k(a, {0.01, 0.02, 0.0}, b, {0.03, 0.0, 0.0}, 1.0);
  EXPECT_NEAR(only_a.mean[0], std::log(4.0), 1e-12);
  EXPECT_NEAR(only_a.var[0], 0.01, 1e-12);
}

TEST(AttemptChoice, ImplausibleLinesGetNoWeightWhateverTheirBic) {
  // Lines that fit far better by BIC still weigh nothing when implausible.
  EXPECT_EQ(line_level_weight(false, -1000, 0), 0.0);
  EXPECT_GT(line_level_weight(true, -1000, 0), 1 - 1e-12);
  EXPECT_NEAR(line_level_weight(true, 0, 2 * std::log(3.0)), 0.75, 1e-12);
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
  // The lines are weighed against G at the fixed level; the levels' mean is as close.
  EXPECT_NE(ch.note.find("G's level: the lines' weight"), std::string::npos) << ch.note;
  for (int c = 0; c < 3; ++c) {
    const double mean_k = std::exp(ch.chosen.uni.params.log_k[c] + ch.log_k_shift[c]);
    EXPECT_NEAR(mean_k / light.k[c], 1, 0.05) << c;
    EXPECT_GE(ch.level_var[c], 0) << c;
  }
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
