#include "shadow/quantisation_noise.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless {
namespace {

TEST(QuantisationNoise, MatchesOneLevelOfTheCurveOverTwelve) {
  shadow::QuantisationNoise q;
  q.configure(CameraResponse{}, 255.0);  // sRGB, 8 bit
  // At encoded level 128: log step of one level = log(lin(128.5) / lin(127.5)).
  const double lin = linearise_value(128.0 / 255.0, {});
  const double step = std::log(linearise_value(128.5 / 255.0, {}) / linearise_value(127.5 / 255.0, {}));
  EXPECT_NEAR(q.log_var(static_cast<float>(lin)), step * step / 12.0, 0.05 * step * step / 12.0);
  // Darker pixels are coarser in log units.
  EXPECT_GT(q.log_var(0.01f), q.log_var(0.2f));
}

TEST(QuantisationNoise, FloatInputIsNotQuantisedAndSixteenBitIsFine) {
  shadow::QuantisationNoise q;
  q.configure(CameraResponse{}, 0.0);
  EXPECT_EQ(q.log_var(0.2f), 0.0f);
  q.configure(CameraResponse{}, 65535.0);
  shadow::QuantisationNoise q8;
  q8.configure(CameraResponse{}, 255.0);
  EXPECT_LT(q.log_var(0.2f), q8.log_var(0.2f) * 1e-4);
}

TEST(QuantisationNoise, ExtremesStayFinite) {
  shadow::QuantisationNoise q;
  q.configure(CameraResponse{}, 255.0);
  for (float v : {0.0f, 1e-9f, 1.0f, 2.0f, NAN}) EXPECT_TRUE(std::isfinite(q.log_var(v))) << v;
}

}  // namespace
}  // namespace probeless
