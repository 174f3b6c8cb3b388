#include "probeless/response.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace probeless;

TEST(Response, SrgbRoundTripAndKnownValues) {
  const CameraResponse srgb{CameraResponse::Kind::Srgb, 0};
  EXPECT_NEAR(linearise_value(0.5, srgb), 0.214041, 1e-6);  // IEC 61966-2-1
  EXPECT_NEAR(linearise_value(0.04045, srgb), 0.04045 / 12.92, 1e-12);
  for (double v = 0; v <= 1.0; v += 0.01) EXPECT_NEAR(encode_value(linearise_value(v, srgb), srgb), v, 1e-9);
}

TEST(Response, GammaAndLinear) {
  const CameraResponse g{CameraResponse::Kind::Gamma, 2.2};
  EXPECT_NEAR(linearise_value(0.5, g), std::pow(0.5, 2.2), 1e-12);
  const CameraResponse lin{CameraResponse::Kind::Linear, 0};
  EXPECT_DOUBLE_EQ(linearise_value(0.3, lin), 0.3);
}

TEST(Response, FlagsSaturatedAndDarkPixels) {
  cv::Mat img(1, 4, CV_8UC3);
  img.at<cv::Vec3b>(0, 0) = {255, 10, 10};  // one channel clipped
  img.at<cv::Vec3b>(0, 1) = {2, 3, 1};      // all dark
  img.at<cv::Vec3b>(0, 2) = {128, 128, 128};
  img.at<cv::Vec3b>(0, 3) = {0, 0, 0};
  const auto lin = linearise(img, {CameraResponse::Kind::Srgb, 0});
  EXPECT_EQ(lin.flags.at<uint8_t>(0, 0), kPixelSaturated);
  EXPECT_EQ(lin.flags.at<uint8_t>(0, 1), kPixelDark);
  EXPECT_EQ(lin.flags.at<uint8_t>(0, 2), 0);
  EXPECT_EQ(lin.flags.at<uint8_t>(0, 3), kPixelDark);
  EXPECT_NEAR(lin.rgb.at<cv::Vec3f>(0, 2)[0], linearise_value(128.0 / 255.0, {CameraResponse::Kind::Srgb, 0}),
              1e-6);
}

TEST(Response, SixteenBitAndNonFinite) {
  cv::Mat img16(1, 1, CV_16UC3, cv::Scalar(65535, 32768, 0));
  const auto lin16 = linearise(img16, {CameraResponse::Kind::Linear, 0});
  EXPECT_FLOAT_EQ(lin16.rgb.at<cv::Vec3f>(0, 0)[0], 1.0f);
  EXPECT_TRUE(lin16.flags.at<uint8_t>(0, 0) & kPixelSaturated);
  cv::Mat f(1, 1, CV_32FC3, cv::Scalar(NAN, 0.5, 0.5));
  const auto linf = linearise(f, {CameraResponse::Kind::Linear, 0});
  EXPECT_TRUE(linf.flags.at<uint8_t>(0, 0) & kPixelNonFinite);
  EXPECT_TRUE(std::isfinite(linf.rgb.at<cv::Vec3f>(0, 0)[0]));
  EXPECT_THROW(linearise(cv::Mat(1, 1, CV_8UC1), {}), std::invalid_argument);
}
