#include "synth/image_formation.hpp"
#include "probeless/response.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace probeless;
using namespace probeless::synth;

TEST(ImageFormation, PerFrameFactorsAreSteps) {
  const auto f = per_frame_factors({{4, 0.5}, {2, 2.0}}, 6);
  EXPECT_EQ(f, (std::vector<double>{1, 1, 2, 2, 0.5, 0.5}));
  EXPECT_EQ(per_frame_factors({}, 3), (std::vector<double>{1, 1, 1}));
}

TEST(ImageFormation, AutomaticKKeepsWhiteSunlitSurfaceBelowSaturation) {
  SynthConfig c;
  const double K = exposure_K(c, true);
  const double white = (c.sun_irradiance_rgb[0] + CV_PI * c.sky_radiance_rgb[0]) / CV_PI;
  EXPECT_NEAR(K * white, 0.9, 1e-12);
  c.exposure_steps = {{3, 1.5}};
  EXPECT_NEAR(exposure_K(c, true) * white * 1.5, 0.9, 1e-12);
  const double K_overcast = exposure_K(c, false);
  EXPECT_NEAR(K_overcast * c.sky_radiance_rgb[2] * 1.5, 0.9, 1e-12);
  c.exposure_K = 0.01;
  EXPECT_EQ(exposure_K(c, true), 0.01);
}

TEST(ImageFormation, EncodesSrgbExactlyWithoutNoise) {
  cv::Mat L(2, 3, CV_32FC3, cv::Scalar(0, 0, 0));
  L.at<cv::Vec3f>(0, 0) = {0.5f, 0.1f, 0.001f};
  L.at<cv::Vec3f>(1, 2) = {3.0f, NAN, -1.0f};
  const cv::Mat px = encode_srgb8(L, 1.0, 0.0, 1, 0, 0);
  ASSERT_EQ(px.type(), CV_8UC3);
  const CameraResponse srgb{CameraResponse::Kind::Srgb, 2.2};
  EXPECT_EQ(px.at<cv::Vec3b>(0, 0)[0], std::lround(255 * encode_value(0.5, srgb)));
  EXPECT_EQ(px.at<cv::Vec3b>(0, 0)[1], std::lround(255 * encode_value(0.1, srgb)));
  EXPECT_EQ(px.at<cv::Vec3b>(1, 2), cv::Vec3b(255, 0, 0)) << "clipped; NaN becomes 0";
  const cv::Mat half = encode_srgb8(L, 2.0, 0.0, 1, 0, 0);
  EXPECT_EQ(half.at<cv::Vec3b>(0, 0)[1], std::lround(255 * encode_value(0.2, srgb)));
}

TEST(ImageFormation, NoiseHasTheRequestedSigmaAndIsReproducible) {
  cv::Mat L(100, 100, CV_32FC3, cv::Scalar(0.2, 0.2, 0.2));
  const cv::Mat clean = encode_srgb8(L, 1.0, 0.0, 1, 0, 0);
  const cv::Mat noisy = encode_srgb8(L, 1.0, 3.0, 1, 0, 0);
  cv::Mat diff;
  clean.convertTo(diff, CV_64FC3);
  cv::Mat n64;
  noisy.convertTo(n64, CV_64FC3);
  diff = n64 - diff;
  cv::Scalar mean, sd;
  cv::meanStdDev(diff.reshape(1), mean, sd);
  EXPECT_NEAR(sd[0], std::sqrt(9.0 + 1.0 / 12.0), 0.15);
  // Noise is added before rounding: the mean is the unrounded value's.
  const double exact = 255 * encode_value(0.2, CameraResponse{CameraResponse::Kind::Srgb, 2.2});
  EXPECT_NEAR(mean[0], exact - std::round(exact), 0.05);
  EXPECT_EQ(cv::norm(noisy, encode_srgb8(L, 1.0, 3.0, 1, 0, 0), cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(noisy, encode_srgb8(L, 1.0, 3.0, 1, 1, 0), cv::NORM_INF), 0.0) << "other frame";
  EXPECT_GT(cv::norm(noisy, encode_srgb8(L, 1.0, 3.0, 1, 0, 1), cv::NORM_INF), 0.0) << "other view";
}
