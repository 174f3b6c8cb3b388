// G's level bracket: k where G is a given share of the shadowed light, and
// the BIC-weighted second moment of the two levels about the fixed one.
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

TEST(LevelBracket, VarianceIsTheLinesWeightTimesTheSquaredRelativeGap) {
  const std::array<double, 3> fixed{std::log(2.0), std::log(2.0), std::log(2.0)};
  const std::array<double, 3> lines{std::log(4.0), std::log(3.0), std::log(2.0)};
  const std::array<double, 3> no_cap{NAN, NAN, NAN};
  const auto full = level_bracket_var(lines, fixed, no_cap, 1.0);
  EXPECT_NEAR(full[0], 1.0, 1e-12);   // k 2 -> 4: d = 1
  EXPECT_NEAR(full[1], 0.25, 1e-12);  // 2 -> 3: d = 0.5
  EXPECT_NEAR(full[2], 0.0, 1e-12);   // the two levels agree
  const auto quarter = level_bracket_var(lines, fixed, no_cap, 0.25);
  EXPECT_NEAR(quarter[0], 0.25, 1e-12);
  // Lines that fit no better than the fixed level (weight 0) add nothing.
  EXPECT_NEAR(level_bracket_var(lines, fixed, no_cap, 0.0)[0], 0.0, 1e-12);
}

TEST(LevelBracket, TheShareCapLimitsTheOtherEnd) {
  const std::array<double, 3> fixed{0, 0, 0}, lines{std::log(5.0), std::log(5.0), std::log(5.0)};
  const auto capped = level_bracket_var(lines, fixed, {2.0, NAN, 8.0}, 1.0);
  EXPECT_NEAR(capped[0], 1.0, 1e-12);   // k 1 -> min(5, 2): d = 1
  EXPECT_NEAR(capped[1], 16.0, 1e-12);  // no cap: the lines' 5
  EXPECT_NEAR(capped[2], 16.0, 1e-12);  // a cap beyond the lines' k does not widen it
}

}  // namespace
}  // namespace probeless::estimate_detail
