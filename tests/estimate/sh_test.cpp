// Spherical harmonics: basis order, analytic projection vs Monte-Carlo
// integration, and the ENU -> y-up rotation.
#include "probeless/sh.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

namespace probeless {
namespace {

// Monte-Carlo C_i = integral L(d) Y_i(d) d(omega) of sky + ground (uniform directions),
// plus the sun delta E * Y_i(s) evaluated in the same frame.
ShCoefficients monte_carlo(const ShEnvironment& env, const cv::Matx33d& frame_from_enu, int n) {
  std::mt19937 rng(42);
  std::normal_distribution<double> N(0, 1);
  ShCoefficients sh{};
  for (int i = 0; i < n; ++i) {
    cv::Vec3d d(N(rng), N(rng), N(rng));
    d /= cv::norm(d);
    const Rgb L = environment_radiance(env, d);
    const auto y = sh_basis(frame_from_enu * d);
    for (int j = 0; j < 9; ++j)
      for (int c = 0; c < 3; ++c) sh[3 * j + c] += L[c] * y[j] * 4 * std::numbers::pi / n;
  }
  const auto ys = sh_basis(frame_from_enu * env.sun_enu);
  for (int j = 0; j < 9; ++j)
    for (int c = 0; c < 3; ++c) sh[3 * j + c] += env.sun_irradiance[c] * ys[j];
  return sh;
}

ShEnvironment example(double gradient, double ground) {
  ShEnvironment env;
  env.sun_irradiance = {620, 582.8, 527};
  env.sun_enu = cv::Vec3d(0.674732, -0.403592, 0.61794);
  env.sky_irradiance = {219, 233.1, 252.9};
  env.sky_gradient = gradient;
  env.ground_radiance = {ground, ground * 0.9, ground * 0.8};
  return env;
}

TEST(Sh, BasisOrderAndValues) {
  const auto y = sh_basis(cv::Vec3d(0.48, 0.6, 0.64));
  EXPECT_NEAR(y[0], 0.282095, 1e-9);
  EXPECT_NEAR(y[1], 0.488603 * 0.6, 1e-9);   // y
  EXPECT_NEAR(y[2], 0.488603 * 0.64, 1e-9);  // z
  EXPECT_NEAR(y[3], 0.488603 * 0.48, 1e-9);  // x
  EXPECT_NEAR(y[4], 1.092548 * 0.48 * 0.6, 1e-9);
  EXPECT_NEAR(y[5], 1.092548 * 0.6 * 0.64, 1e-9);
  EXPECT_NEAR(y[6], 0.315392 * (3 * 0.64 * 0.64 - 1), 1e-9);
  EXPECT_NEAR(y[7], 1.092548 * 0.48 * 0.64, 1e-9);
  EXPECT_NEAR(y[8], 0.546274 * (0.48 * 0.48 - 0.36), 1e-9);
}

TEST(Sh, ProjectionMatchesMonteCarloEnu) {
  for (double g : {0.0, 1.2}) {
    for (double ground : {0.0, 20.0}) {
      const auto env = example(g, ground);
      const auto a = project_environment_enu(env);
      const auto mc = monte_carlo(env, cv::Matx33d::eye(), 400000);
      for (int i = 0; i < 27; ++i) EXPECT_NEAR(a[i], mc[i], 0.6 + 0.01 * std::abs(mc[i])) << "coef " << i;
    }
  }
}

TEST(Sh, YupRotationMatchesMonteCarlo) {
  const auto env = example(0.5, 10.0);
  const auto yup = rotate_sh(project_environment_enu(env), yup_from_enu());
  const auto mc = monte_carlo(env, yup_from_enu(), 400000);
  for (int i = 0; i < 27; ++i) EXPECT_NEAR(yup[i], mc[i], 0.6 + 0.01 * std::abs(mc[i])) << "coef " << i;
}

TEST(Sh, YupFrameIsEastUpSouth) {
  const cv::Matx33d R = yup_from_enu();
  EXPECT_EQ(R * cv::Vec3d(1, 0, 0), cv::Vec3d(1, 0, 0));   // East -> x
  EXPECT_EQ(R * cv::Vec3d(0, 0, 1), cv::Vec3d(0, 1, 0));   // Up -> y
  EXPECT_EQ(R * cv::Vec3d(0, 1, 0), cv::Vec3d(0, 0, -1));  // North -> -z (z = South)
  // A sun due north-up: its delta in y-up is Y(d') with d' = (0, up, -north).
  ShEnvironment env;
  env.sun_irradiance = {1, 1, 1};
  env.sun_enu = cv::Vec3d(0, 0.6, 0.8);
  const auto yup = rotate_sh(project_environment_enu(env), R);
  const auto y = sh_basis(cv::Vec3d(0, 0.8, -0.6));
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(yup[3 * i], y[i], 1e-9);
}

TEST(Sh, SunBelowHorizonAddsNothing) {
  ShEnvironment env;
  env.sun_irradiance = {100, 100, 100};
  env.sun_enu = cv::Vec3d(0.8, 0, -0.6);
  const auto a = project_environment_enu(env);
  for (double v : a) EXPECT_EQ(v, 0.0);
}

TEST(Sh, FloatsAreFinite) {
  ShCoefficients sh{};
  sh[3] = NAN;
  const auto f = to_float(sh);
  EXPECT_EQ(f[3], 0.0f);
}

}  // namespace
}  // namespace probeless
