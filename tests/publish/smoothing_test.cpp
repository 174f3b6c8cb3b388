#include "publish/smoothing.hpp"

#include "probeless/sh.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless::publish {
namespace {

Illumination light(double seconds, double sky, double sun) {
  Illumination il;
  il.valid = true;
  il.model = LightModel::SunUniformSky;
  il.t = TimePoint{} + std::chrono::nanoseconds(static_cast<std::int64_t>(seconds * 1e9));
  il.sun_direction_enu = cv::normalize(cv::Vec3d(0.3, 0.5, 0.8));
  il.sky_irradiance = {sky, sky, sky};
  il.sun_irradiance = {sun, sun, sun};
  il.ground_albedo = {0.2, 0.2, 0.2};
  return il;
}

TEST(LightSmoother, StepResponseIsFirstOrderWithTheTimeConstant) {
  LightSmoother s(2.0);
  EXPECT_EQ(s.apply(light(0, 1.0, 3.0)).sky_irradiance[0], 1.0);  // the first frame passes
  Illumination out;
  for (int i = 1; i <= 20; ++i) out = s.apply(light(0.1 * i, 2.0, 5.0));  // a step at t = 0
  // After 2 s = tau: 1 - 1/e of the step.
  const double reached = 1.0 - std::exp(-1.0);
  EXPECT_NEAR(out.sky_irradiance[1], 1.0 + reached * 1.0, 1e-9);
  EXPECT_NEAR(out.sun_irradiance[2], 3.0 + reached * 2.0, 1e-9);
}

TEST(LightSmoother, ShStayTheSunDeltaApartAndFollowTheSmoothedLevels) {
  LightSmoother s(1.0);
  s.apply(light(0, 1.0, 3.0));
  const Illumination out = s.apply(light(0.5, 2.0, 5.0));
  const auto y = sh_basis(out.sun_direction_enu);
  for (int i = 0; i < 9; ++i)
    EXPECT_NEAR(static_cast<double>(out.sh_enu[3 * i]) - out.sh_ambient_enu[3 * i],
                out.sun_irradiance[0] * y[i], 1e-5);
  // Y00 coefficient of the ambient: uniform sky 2 pi L0 Y00 = 2 E_sky Y00 plus the ground's.
  const double ground =
      0.2 * (out.sky_irradiance[0] + out.sun_direction_enu[2] * out.sun_irradiance[0]) / CV_PI;
  EXPECT_NEAR(out.sh_ambient_enu[0], 0.282095 * 2 * (out.sky_irradiance[0] + CV_PI * ground), 1e-5);
  EXPECT_NEAR(out.ground_radiance[0], ground, 1e-12);
}

TEST(LightSmoother, NoEstimateOrTimeGoingBackRestarts) {
  LightSmoother s(5.0);
  s.apply(light(0, 1.0, 3.0));
  Illumination none;
  EXPECT_FALSE(s.apply(none).valid);
  EXPECT_EQ(s.apply(light(1, 4.0, 3.0)).sky_irradiance[0], 4.0);
  EXPECT_EQ(s.apply(light(0.5, 7.0, 3.0)).sky_irradiance[0], 7.0);  // a replay that starts over
  EXPECT_LT(s.apply(light(1.5, 1.0, 3.0)).sky_irradiance[0], 7.0);
}

}  // namespace
}  // namespace probeless::publish
