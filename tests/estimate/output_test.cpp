// The published SH: total and ambient, and the ground below the horizon.
#include "estimate/output.hpp"
#include "probeless/sh.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace probeless::estimate_detail {
namespace {

constexpr double kPi = std::numbers::pi;

// Irradiance on a surface of normal n from radiance SH (Ramamoorthi and
// Hanrahan): E(n) = sum_l A_l sum_m c_lm Y_lm(n), A = pi, 2 pi / 3, pi / 4.
Rgb irradiance(const std::array<float, 27>& sh, const cv::Vec3d& n) {
  const auto y = sh_basis(n);
  const double band[9] = {kPi,     2 * kPi / 3, 2 * kPi / 3, 2 * kPi / 3, kPi / 4,
                          kPi / 4, kPi / 4,     kPi / 4,     kPi / 4};
  Rgb e{};
  for (int i = 0; i < 9; ++i)
    for (int c = 0; c < 3; ++c) e[c] += band[i] * sh[3 * i + c] * y[i];
  return e;
}

Illumination sunny(double ground_albedo) {
  EstimateState st;
  st.model = LightModel::SunUniformSky;
  st.sky_rel = {0.30, 0.32, 0.36};
  st.k = {3.0, 2.7, 2.2};
  const cv::Vec3d s = cv::normalize(cv::Vec3d(0.5, -0.4, 0.6));
  SunInput sun;
  sun.direction_enu = s;
  sun.above_horizon = true;
  EstimatorConfig cfg;
  cfg.ground_albedo = ground_albedo;
  return make_illumination(st, sun, s, 1.0, TimePoint{}, 0, cfg);
}

TEST(OutputSh, TotalMinusAmbientIsExactlyTheSunDelta) {
  const Illumination il = sunny(0.3);
  const auto y = sh_basis(il.sun_direction_enu);
  for (int i = 0; i < 9; ++i)
    for (int c = 0; c < 3; ++c) {
      const double delta = static_cast<double>(il.sh_enu[3 * i + c]) - il.sh_ambient_enu[3 * i + c];
      // float round-off of two numbers of about 1
      EXPECT_NEAR(delta, il.sun_irradiance[c] * y[i], 4e-7) << "coefficient " << i << " channel " << c;
    }
  // And the ambient SH carry no sun: their up-facing irradiance is the sky's
  // (at L2 a uniform hemisphere lights the opposite pole with exactly 0).
  const Rgb e_up = irradiance(il.sh_ambient_enu, {0, 0, 1});
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(e_up[c], il.sky_irradiance[c], 1e-5) << c;
}

TEST(OutputSh, GroundLightsDownFacingSurfacesAndVanishesForBlackGround) {
  const Illumination grey = sunny(0.3);
  const double s_up = grey.sun_direction_enu[2];
  const Rgb down = irradiance(grey.sh_ambient_enu, {0, 0, -1});
  for (int c = 0; c < 3; ++c) {
    const double E_up = grey.sky_irradiance[c] + s_up * grey.sun_irradiance[c];
    EXPECT_NEAR(grey.ground_radiance[c], 0.3 * E_up / kPi, 1e-12);
    // A uniform lower hemisphere of radiance L lights a down-facing surface with pi L.
    EXPECT_NEAR(down[c], kPi * grey.ground_radiance[c], 1e-5 * E_up) << c;
    EXPECT_GT(down[c], 0.2 * E_up);
  }
  const Illumination black = sunny(0.0);
  const Rgb none = irradiance(black.sh_ambient_enu, {0, 0, -1});
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(black.ground_radiance[c], 0.0);
    EXPECT_NEAR(none[c], 0.0, 1e-6) << c;
  }
}

TEST(OutputSh, MeasuredGroundAlbedoReproducesTheGroundsColour) {
  Illumination il = sunny(0.0);
  const cv::Vec3d mean(0.21, 0.19, 0.15);
  const auto albedo = measured_ground_albedo(il, mean);
  ASSERT_TRUE(albedo);
  set_environment_sh(il, *albedo);
  // A Lambertian ground shows its own radiance: the published one is its colour.
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(il.ground_radiance[c], mean[c], 1e-12) << c;
  EXPECT_FALSE(measured_ground_albedo(il, {NAN, 0.1, 0.1}));
  EXPECT_FALSE(measured_ground_albedo(il, {-0.1, 0.1, 0.1}));
  EXPECT_FALSE(measured_ground_albedo(Illumination{}, mean));  // no light to tell it by
  const auto white = measured_ground_albedo(il, {50, 50, 50});
  ASSERT_TRUE(white);
  EXPECT_EQ((*white)[0], 1.0);  // clamped: brighter than white is a light, not a ground
}

}  // namespace
}  // namespace probeless::estimate_detail
