// The sky's shape and its horizontal irradiance against closed forms and the
// path-traced bright-horizon recording's own integral.
#include "synth/sky_shape.hpp"

#include <gtest/gtest.h>

#include <cmath>

using probeless::synth::SkyShape;

TEST(SkyShape, UniformIsOneEverywhere) {
  const SkyShape s;
  EXPECT_TRUE(s.uniform());
  EXPECT_EQ(s.factor({0, 0, 1}), 1.0);
  EXPECT_EQ(s.factor({1, 0, 0}), 1.0);
  EXPECT_EQ(s.horizontal_factor(), 1.0);
}

TEST(SkyShape, HorizonBrighteningIntegratesToOnePlusAThird) {
  // (1/pi) integral of (1 + A (1 - mu)) mu d(omega) = 1 + A (1 - 2/3).
  SkyShape s;
  s.horizon = 0.6;
  EXPECT_NEAR(s.horizontal_factor(), 1 + 0.6 / 3, 1e-5);
  EXPECT_NEAR(s.factor({0, 0, 1}), 1.0, 1e-12);
  EXPECT_NEAR(s.factor({1, 0, 0}), 1.6, 1e-12);
}

TEST(SkyShape, CircumsolarAtTheZenithSunIntegratesInClosedForm) {
  // Sun at the zenith: (1/pi) integral of B mu^p mu d(omega) = 2 B / (p + 2).
  SkyShape s;
  s.circumsolar = 1.8;
  s.power = 6;
  EXPECT_NEAR(s.horizontal_factor(), 1 + 2 * 1.8 / 8, 1e-5);
  EXPECT_NEAR(s.factor({0, 0, 1}), 2.8, 1e-12);
  EXPECT_NEAR(s.factor({1, 0, 0}), 1.0, 1e-12);  // 90 deg from the sun
}

TEST(SkyShape, MatchesTheBrightHorizonRecordingsIntegral) {
  // The path-traced bright-horizon recording: horizon 0.6, circumsolar 1.8,
  // power 6, sun (0.441154, 0.216099, 0.871025); its truth gives
  // integral f d_z d(omega) = 5.1422852 (E_sky_horizontal / L_sky).
  SkyShape s;
  s.horizon = 0.6;
  s.circumsolar = 1.8;
  s.power = 6;
  s.sun = cv::normalize(cv::Vec3d(0.441154, 0.216099, 0.871025));
  EXPECT_NEAR(s.horizontal_factor() * M_PI, 5.1422852, 2e-3);
}
