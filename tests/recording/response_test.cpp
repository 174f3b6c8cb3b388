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

namespace {

// The flags by their definition, channel by channel.
std::uint8_t flags_by_definition(const cv::Vec3b& v, const ResponseConfig& c) {
  std::uint8_t f = 0;
  bool all_dark = true;
  for (int i = 0; i < 3; ++i) {
    if (v[i] >= c.saturation_level * 255.0) f |= kPixelSaturated;
    if (v[i] >= c.dark_level * 255.0) all_dark = false;
  }
  return all_dark ? static_cast<std::uint8_t>(f | kPixelDark) : f;
}

}  // namespace

TEST(Response, EveryEightBitLevelTakesItsValueAndFlags) {
  // Each level in each channel, beside levels either side of both
  // thresholds, which lie between levels (250.5, 7.5) and on one (8).
  for (const ResponseConfig config : {ResponseConfig{}, ResponseConfig{250.5 / 255.0, 7.5 / 255.0}}) {
    cv::Mat img(3, 256 * 3, CV_8UC3);
    for (int x = 0; x < img.cols; ++x) {
      const auto level = static_cast<std::uint8_t>(x / 3);
      const auto other = static_cast<std::uint8_t>(x % 3 == 0 ? 0 : x % 3 == 1 ? 8 : 251);
      img.at<cv::Vec3b>(0, x) = {level, other, 0};
      img.at<cv::Vec3b>(1, x) = {other, 7, level};
      img.at<cv::Vec3b>(2, x) = {level, level, level};
    }
    const CameraResponse srgb{CameraResponse::Kind::Srgb, 0};
    const LinearImage lin = linearise(img, srgb, config);
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) {
        const cv::Vec3b v = img.at<cv::Vec3b>(y, x);
        ASSERT_EQ(lin.flags.at<std::uint8_t>(y, x), flags_by_definition(v, config)) << y << ", " << x;
        for (int c = 0; c < 3; ++c)
          ASSERT_EQ(lin.rgb.at<cv::Vec3f>(y, x)[c], static_cast<float>(linearise_value(v[c] / 255.0, srgb)));
      }
  }
}

TEST(Response, SixteenBitThresholdsBetweenLevels) {
  // Saturation at 65000.5 (between two levels), darkness at 100.
  const ResponseConfig config{65000.5 / 65535.0, 100.0 / 65535.0};
  cv::Mat img(1, 4, CV_16UC3);
  img.at<cv::Vec<std::uint16_t, 3>>(0, 0) = {65000, 0, 0};  // below saturation, dark
  img.at<cv::Vec<std::uint16_t, 3>>(0, 1) = {65001, 0, 0};  // saturated
  img.at<cv::Vec<std::uint16_t, 3>>(0, 2) = {99, 99, 99};   // dark
  img.at<cv::Vec<std::uint16_t, 3>>(0, 3) = {99, 100, 99};  // one channel at the dark level
  const LinearImage lin = linearise(img, {CameraResponse::Kind::Linear, 0}, config);
  EXPECT_EQ(lin.flags.at<std::uint8_t>(0, 0), 0);
  EXPECT_EQ(lin.flags.at<std::uint8_t>(0, 1), kPixelSaturated);
  EXPECT_EQ(lin.flags.at<std::uint8_t>(0, 2), kPixelDark);
  EXPECT_EQ(lin.flags.at<std::uint8_t>(0, 3), 0);
  EXPECT_FLOAT_EQ(lin.rgb.at<cv::Vec3f>(0, 1)[0], static_cast<float>(65001.0 / 65535.0));
}

// Into buffers of the right shape: written in place, every pixel, and the same
// values and flags as a fresh linearise (the buffers' old content and the
// previous image's response and full scale leave no trace).
TEST(Response, LineariseIntoReusesBuffersOfTheRightShape) {
  cv::Mat img(3, 4, CV_8UC3);
  cv::randu(img, 0, 256);
  const CameraResponse srgb{CameraResponse::Kind::Srgb, 0};
  LinearImage out{cv::Mat(3, 4, CV_32FC3, cv::Scalar::all(-7)), cv::Mat(3, 4, CV_8UC1, cv::Scalar(0xff))};
  const uchar* rgb_data = out.rgb.data;
  const uchar* flags_data = out.flags.data;
  linearise_into(img, srgb, {}, out);
  EXPECT_EQ(out.rgb.data, rgb_data);
  EXPECT_EQ(out.flags.data, flags_data);
  const LinearImage fresh = linearise(img, srgb);
  EXPECT_EQ(cv::norm(out.rgb, fresh.rgb, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(out.flags, fresh.flags, cv::NORM_INF), 0.0);
  EXPECT_EQ(out.full_scale, 255.0);

  cv::Mat f(3, 4, CV_32FC3, cv::Scalar(0.25, 0.5, 1.0));
  linearise_into(f, srgb, {}, out);
  EXPECT_EQ(out.rgb.data, rgb_data);
  EXPECT_EQ(out.full_scale, 0.0);
  EXPECT_EQ(out.response.kind, linearise(f, srgb).response.kind);

  linearise_into(cv::Mat(2, 2, CV_8UC3, cv::Scalar::all(10)), srgb, {}, out);  // another size: fresh buffers
  EXPECT_EQ(out.rgb.size(), cv::Size(2, 2));
  EXPECT_EQ(out.flags.size(), cv::Size(2, 2));
}
