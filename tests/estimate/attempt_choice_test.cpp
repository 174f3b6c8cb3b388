// The choice between the ratio vote, the lines and G at a fixed level.
#include "estimate/attempt_choice.hpp"
#include "estimate/level_bracket.hpp"
#include "frame_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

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

// A fixed-level choice whose inliers are pairs under k with G the share h of
// the shadowed light (S = 1): G's part of k is known from the samples.
struct FixedLevelChoice {
  std::vector<Sample> samples;
  AttemptChoice choice;
  FixedLevelChoice(double k, double h) {
    for (int i = 0; i < 20; ++i) {
      Sample s;
      s.has_indirect = true;
      s.v_shadow = 0.4 + 0.02 * i;
      s.v_lit = 0.9;
      s.cos_sun = 0.5 + 0.01 * i;
      const double gs = s.v_shadow * h / (1 - h);
      for (int c = 0; c < 3; ++c) {
        s.g_shadow[c] = s.g_lit[c] = gs;
        s.log_ratio[c] = std::log((s.v_shadow + gs) / (s.v_lit + s.cos_sun * k + gs));
      }
      samples.push_back(s);
    }
    Attempt& a = choice.chosen;
    a.ok = a.lines = a.fixed_level = true;
    for (const Sample& s : samples) a.inliers.push_back(&s);
    a.uni.params.log_k = {std::log(k), std::log(k), std::log(k)};
  }
};

TEST(AttemptChoice, AFixedLevelCarriesTheAlbedosSpread) {
  EstimatorConfig cfg;
  FixedLevelChoice f(4.0, 0.4);
  add_albedo_spread(cfg, f.choice);
  const double k0 = k_without_indirect(f.choice.chosen.inliers)[0];
  ASSERT_LT(k0, 4.0);
  const double expect = std::pow(cfg.albedo_log_sigma * (1 - k0 / 4.0), 2);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(f.choice.level_var[c], expect, 1e-9) << c;
  EXPECT_NE(f.choice.note.find("known to the albedo's spread"), std::string::npos);
  // A wider bracket from the lines is kept as it is: one uncertainty, not two.
  FixedLevelChoice wide(4.0, 0.4);
  wide.choice.level_var = {1.0, 0.0, 1.0};
  add_albedo_spread(cfg, wide.choice);
  EXPECT_EQ(wide.choice.level_var[0], 1.0);
  EXPECT_NEAR(wide.choice.level_var[1], expect, 1e-9);
}

TEST(AttemptChoice, NoAlbedoSpreadWithoutAFixedLevel) {
  EstimatorConfig cfg;
  FixedLevelChoice lines(4.0, 0.4), ratio(4.0, 0.4), none(4.0, 1e-9);
  lines.choice.chosen.fixed_level = false;  // the lines' own level rests on no albedo
  ratio.choice.chosen.lines = ratio.choice.chosen.fixed_level = false;  // no G
  for (AttemptChoice* c : {&lines.choice, &ratio.choice}) {
    add_albedo_spread(cfg, *c);
    EXPECT_EQ(c->level_var[0], 0.0);
    EXPECT_TRUE(c->note.empty()) << c->note;
  }
  add_albedo_spread(cfg, none.choice);  // G that adds nothing to k: no spread from its level
  EXPECT_NEAR(none.choice.level_var[0], 0.0, 1e-12);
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
