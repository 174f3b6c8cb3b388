// The absolute level: the albedo prior's median S per channel, and the white
// balance that makes a white up-facing surface grey.
#include "estimate/level.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace probeless::estimate_detail {
namespace {

// A lit pixel of albedo rho under sky level S (per channel), sun ratio k and
// indirect light G: P = rho / pi (S V + (n.s) k S + G).
Sample lit_pixel(double rho, const std::array<double, 3>& S, const std::array<double, 3>& k, double v,
                 double cos_sun, double g = 0) {
  Sample s;
  s.v_lit = v;
  s.cos_sun = cos_sun;
  s.has_indirect = g > 0;
  for (int c = 0; c < 3; ++c) {
    s.g_lit[c] = g;
    s.p_lit[c] = rho / std::numbers::pi * (S[c] * v + cos_sun * k[c] * S[c] + g);
  }
  return s;
}

ModelParams params(const std::array<double, 3>& k, bool indirect) {
  ModelParams p;
  for (int c = 0; c < 3; ++c) p.log_k[c] = std::log(k[c]);
  p.indirect = indirect;
  return p;
}

TEST(Level, AlbedoPriorRecoversTheLevelWhenTheAlbedoIsThePrior) {
  const std::array<double, 3> S{0.3, 0.4, 0.5}, k{3, 2.5, 2};
  std::vector<Sample> s;
  for (int i = 0; i < 9; ++i) s.push_back(lit_pixel(0.25, S, k, 0.5 + 0.05 * i, 0.3 + 0.07 * i));
  std::vector<const Sample*> ptr;
  for (const auto& x : s) ptr.push_back(&x);
  const auto level = albedo_prior_level(ptr, params(k, false), LightModel::SunUniformSky, 0.25);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(level[c], S[c], 1e-12) << c;
  // An albedo twice the prior reads as twice the light: the prior sets the scale.
  const auto doubled = albedo_prior_level(ptr, params(k, false), LightModel::SunUniformSky, 0.125);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(doubled[c], 2 * S[c], 1e-12) << c;
}

TEST(Level, IndirectLightIsRemovedOnlyWhenTheModelCarriesIt) {
  const std::array<double, 3> S{0.3, 0.3, 0.3}, k{3, 3, 3};
  const Sample s = lit_pixel(0.25, S, k, 0.6, 0.5, 0.2);
  const std::vector<const Sample*> ptr{&s};
  const auto with_g = albedo_prior_level(ptr, params(k, true), LightModel::SunUniformSky, 0.25);
  const auto without_g = albedo_prior_level(ptr, params(k, false), LightModel::SunUniformSky, 0.25);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(with_g[c], S[c], 1e-12) << c;
    EXPECT_GT(without_g[c], S[c] * 1.1) << c;  // G read as sky and sun
  }
}

TEST(Level, NoUsablePixelGivesNaN) {
  Sample dark;
  dark.cos_sun = 0.5;  // p_lit = 0: S = 0 is not a level
  const std::vector<const Sample*> ptr{&dark};
  const auto level = albedo_prior_level(ptr, params({2, 2, 2}, false), LightModel::SunUniformSky, 0.25);
  for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isnan(level[c])) << c;
  EXPECT_TRUE(std::isnan(albedo_prior_level({}, params({2, 2, 2}, false), LightModel::SkyOnly, 0.25)[0]));
}

TEST(Level, WhiteBalanceMakesTheUpFacingIrradianceGreyAtTheSameLuminance) {
  const std::array<double, 3> S{0.2, 0.3, 0.5}, k{4, 3, 2};
  const double z = 0.6;
  const auto wb = white_balanced(S, k, z);
  std::array<double, 3> up_before{}, up_after{};
  for (int c = 0; c < 3; ++c) {
    up_before[c] = S[c] * (1 + z * k[c]);
    up_after[c] = wb[c] * (1 + z * k[c]);
  }
  EXPECT_NEAR(up_after[0], up_after[1], 1e-12);
  EXPECT_NEAR(up_after[1], up_after[2], 1e-12);
  EXPECT_NEAR(luminance(up_after), luminance(up_before), 1e-12);
  // A sun below the horizon adds nothing to the up-facing irradiance.
  const auto night = white_balanced(S, k, -0.2);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(night[c], luminance(S), 1e-12) << c;
}

TEST(Level, TheCamerasExposureIsTheLevelWhenItHasOneElseTheImagesElseOne) {
  ExposureInput ex;
  EXPECT_EQ(exposure_level(ex), 1.0);  // nothing known: a fixed exposure
  ex.level = 0.21;
  EXPECT_EQ(exposure_level(ex), 0.21);
  ex.camera_exposure = 6250.0;  // 5000 us at 1.94 dB
  EXPECT_EQ(exposure_level(ex), 6250.0);
  ex.level = NAN;
  EXPECT_EQ(exposure_level(ex), 6250.0);
  for (double unusable : {0.0, -1.0, double(NAN), double(INFINITY)}) {
    ex.camera_exposure = unusable;
    ex.level = 0.21;
    EXPECT_EQ(exposure_level(ex), 0.21) << unusable;
    ex.level = -3;
    EXPECT_EQ(exposure_level(ex), 1.0) << unusable;
  }
}

}  // namespace
}  // namespace probeless::estimate_detail
