// G's level bracket: k where G is a given share of the shadowed light, and
// the BIC-weighted second moment of the two levels about the fixed one, and
// how far k moves with the albedo a fixed level rests on.
#include "estimate/level_bracket.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless::estimate_detail {
namespace {

// A shadowed/lit pair under k (per channel) whose shadowed light is the share
// h of G: shadow S (V_s + G_s), lit S (V_l + (n.s) k + G_l), S = 1.
Sample pair_with_share(double k, double h, double v_s, double v_l, double cos_sun) {
  Sample s;
  s.has_indirect = true;
  s.v_shadow = v_s;
  s.v_lit = v_l;
  s.cos_sun = cos_sun;
  const double gs = v_s * h / (1 - h), gl = 0.5 * gs;
  for (int c = 0; c < 3; ++c) {
    s.g_shadow[c] = gs;
    s.g_lit[c] = gl;
    s.log_ratio[c] = std::log((v_s + gs) / (v_l + cos_sun * k + gl));
  }
  return s;
}

TEST(LevelBracket, KAtTheShareRecoversTheKOfThatShare) {
  const Sample a = pair_with_share(3.0, 0.4, 0.5, 0.8, 0.6), b = pair_with_share(3.0, 0.4, 0.3, 0.9, 0.4);
  const std::vector<const Sample*> ptr{&a, &b};
  const auto k = k_at_indirect_share(ptr, 0.4);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(k[c], 3.0, 1e-9) << c;
  // A larger share claims more of the shadowed light for G: a larger k.
  EXPECT_GT(k_at_indirect_share(ptr, 0.6)[0], 3.0);
  EXPECT_TRUE(std::isnan(k_at_indirect_share(ptr, 1.0)[0]));  // not a share
  Sample no_g = a;
  no_g.has_indirect = false;
  EXPECT_TRUE(std::isnan(k_at_indirect_share({&no_g}, 0.4)[0]));
}

TEST(LevelBracket, TheShareCapLimitsTheLinesEnd) {
  const std::array<double, 3> lines{std::log(5.0), std::log(5.0), std::log(5.0)};
  const auto end = plausible_line_log_k(lines, {2.0, NAN, 8.0});
  EXPECT_NEAR(end[0], std::log(2.0), 1e-12);  // the cap below the lines' k: the cap
  EXPECT_NEAR(end[1], std::log(5.0), 1e-12);  // no cap: the lines' own
  EXPECT_NEAR(end[2], std::log(5.0), 1e-12);  // a cap beyond the lines' k does not move it
  EXPECT_NEAR(plausible_line_log_k(lines, {-1.0, 0.0, 5.0})[0], std::log(5.0), 1e-12);  // no k
}

TEST(LevelBracket, KWithoutIndirectIsTheRatioModelsK) {
  // G is 40 % of the shadowed light: ignoring it, the ratio model's k is low.
  const Sample a = pair_with_share(3.0, 0.4, 0.5, 0.8, 0.6), b = pair_with_share(3.0, 0.4, 0.3, 0.9, 0.4);
  const auto k0 = k_without_indirect({&a, &b});
  for (int c = 0; c < 3; ++c) {
    EXPECT_LT(k0[c], 3.0) << c;
    EXPECT_GT(k0[c], 0.0) << c;
  }
  const Sample none = pair_with_share(3.0, 1e-9, 0.5, 0.8, 0.6);  // no G: the ratio model is exact
  EXPECT_NEAR(k_without_indirect({&none})[0], 3.0, 1e-6);
  EXPECT_TRUE(std::isnan(k_without_indirect({})[0]));
}

TEST(LevelBracket, TheAlbedosSpreadMovesKByGsShareOfIt) {
  // G adds nothing to k: the albedo its level rests on does not matter.
  EXPECT_EQ(albedo_level_var({0.0, 0.0, 0.0}, 0.4)[0], 0.0);
  // G doubles k (shift ln 2): half of k scales with the albedo.
  const auto v = albedo_level_var({std::log(2.0), std::log(1.25), 0.0}, 0.4);
  EXPECT_NEAR(v[0], std::pow(0.4 * 0.5, 2), 1e-12);
  EXPECT_NEAR(v[1], std::pow(0.4 * 0.2, 2), 1e-12);
  EXPECT_EQ(v[2], 0.0);
  // Nearly all of k from G: the albedo's whole spread.
  EXPECT_NEAR(albedo_level_var({20.0, 0, 0}, 0.4)[0], 0.16, 1e-9);
  EXPECT_EQ(albedo_level_var({std::log(2.0), 0, 0}, 0.0)[0], 0.0);  // an albedo known exactly
  EXPECT_EQ(albedo_level_var({NAN, 0, 0}, 0.4)[0], 0.0);
}

TEST(LevelBracket, TheAlbedosSpreadMatchesKAtAnotherAlbedo) {
  // At a fixed level the albedo scales G/S: k at albedo x e^sigma against k at
  // the albedo is the slope albedo_level_var states (to first order).
  const double k = 3.0, h = 0.4, v_s = 0.5, v_l = 0.8, cs = 0.6, sigma = 0.05;
  const Sample a = pair_with_share(k, h, v_s, v_l, cs);
  const double r = std::exp(a.log_ratio[0]);
  const double gs = a.g_shadow[0] * std::exp(sigma), gl = a.g_lit[0] * std::exp(sigma);
  const double k_scaled = ((v_s + gs) / r - v_l - gl) / cs;
  const double shift = std::log(k / k_without_indirect({&a})[0]);
  EXPECT_NEAR(std::log(k_scaled / k), std::sqrt(albedo_level_var({shift, 0, 0}, sigma)[0]), 1e-3);
}

}  // namespace
}  // namespace probeless::estimate_detail
