#include "aravis/pixel_format.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace probeless::drivers {
namespace {

RawImage raw(const std::vector<std::uint8_t>& bytes, int w, int h, std::uint32_t format) {
  return RawImage{bytes.data(), bytes.size(), w, h, format};
}

// A uniform colour as a camera's Bayer sensor sees it; `pattern` is the 2x2
// GenICam order ("RGGB" = R at (0,0), G at (0,1), G at (1,0), B at (1,1)).
std::vector<std::uint8_t> mosaic(const std::string& pattern, int w, int h, cv::Vec3b rgb) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(w * h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const char c = pattern[static_cast<std::size_t>((y % 2) * 2 + x % 2)];
      out[static_cast<std::size_t>(y * w + x)] = c == 'R' ? rgb[0] : c == 'G' ? rgb[1] : rgb[2];
    }
  return out;
}

TEST(PixelFormat, EachBayerPatternDemosaicsToTheRightColour) {
  const cv::Vec3b colour(200, 100, 40);
  const std::pair<const char*, std::uint32_t> cases[] = {{"RGGB", pfnc::kBayerRG8},
                                                         {"GRBG", pfnc::kBayerGR8},
                                                         {"GBRG", pfnc::kBayerGB8},
                                                         {"BGGR", pfnc::kBayerBG8}};
  for (const auto& [pattern, format] : cases) {
    const auto bytes = mosaic(pattern, 8, 8, colour);
    const cv::Mat rgb = to_rgb(raw(bytes, 8, 8, format));
    ASSERT_EQ(rgb.type(), CV_8UC3);
    const cv::Vec3b centre = rgb.at<cv::Vec3b>(4, 4);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(centre[c], colour[c], 2) << pattern << " channel " << c;
  }
}

TEST(PixelFormat, RgbBgrAndMonoKeepTheirValuesInRgbOrder) {
  const std::vector<std::uint8_t> px = {10, 20, 30, 40, 50, 60};
  EXPECT_EQ(to_rgb(raw(px, 2, 1, pfnc::kRGB8)).at<cv::Vec3b>(0, 1), cv::Vec3b(40, 50, 60));
  EXPECT_EQ(to_rgb(raw(px, 2, 1, pfnc::kBGR8)).at<cv::Vec3b>(0, 1), cv::Vec3b(60, 50, 40));
  EXPECT_EQ(to_rgb(raw(px, 3, 2, pfnc::kMono8)).at<cv::Vec3b>(1, 2), cv::Vec3b(60, 60, 60));
}

TEST(PixelFormat, TheViewOfRgbDataIsTheBufferAndOtherFormatsAreConverted) {
  const std::vector<std::uint8_t> px = {10, 20, 30, 40, 50, 60};
  const cv::Mat view = rgb_view(raw(px, 2, 1, pfnc::kRGB8));
  EXPECT_EQ(view.data, px.data());  // no copy: the caller copies the views out
  EXPECT_EQ(view.at<cv::Vec3b>(0, 1), cv::Vec3b(40, 50, 60));
  EXPECT_NE(to_rgb(raw(px, 2, 1, pfnc::kRGB8)).data, px.data());
  const cv::Mat bgr = rgb_view(raw(px, 2, 1, pfnc::kBGR8));
  EXPECT_NE(bgr.data, px.data());
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 1), cv::Vec3b(60, 50, 40));
  EXPECT_THROW(rgb_view(raw(px, 3, 1, pfnc::kRGB8)), std::invalid_argument);  // 9 bytes needed
}

TEST(PixelFormat, TwelveBitMonoFillsTheSixteenBitRange) {
  const std::vector<std::uint16_t> px = {4095, 1};
  const RawImage image{px.data(), px.size() * 2, 2, 1, pfnc::kMono12};
  const cv::Mat rgb = to_rgb(image);
  ASSERT_EQ(rgb.type(), CV_16UC3);
  EXPECT_EQ(rgb.at<cv::Vec3w>(0, 0)[1], 65520);
  EXPECT_EQ(rgb.at<cv::Vec3w>(0, 1)[2], 16);
}

TEST(PixelFormat, YuyvGreyStaysGrey) {
  // Two grey pixels (U = V = 128). BT.601 video range: RGB = 1.164 (Y - 16) = 130.4 for Y = 128.
  const std::vector<std::uint8_t> yuyv = {128, 128, 128, 128};
  const cv::Vec3b p = to_rgb(raw(yuyv, 2, 1, pfnc::kYUV422_YUYV)).at<cv::Vec3b>(0, 1);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c], 130, 1);
  const std::vector<std::uint8_t> uyvy = {128, 235, 128, 235};  // white in U Y V Y order
  const cv::Vec3b w = to_rgb(raw(uyvy, 2, 1, pfnc::kYUV422_UYVY)).at<cv::Vec3b>(0, 0);
  for (int c = 0; c < 3; ++c) EXPECT_GE(w[c], 254);
}

TEST(PixelFormat, ErrorsNameTheFormatAndTheSize) {
  const std::vector<std::uint8_t> px(10);
  try {
    to_rgb(raw(px, 4, 4, pfnc::kMono8));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Mono8 4x4 needs 16 bytes, the buffer has 10"), std::string::npos)
        << e.what();
  }
  try {
    to_rgb(raw(px, 1, 1, 0x01100025u));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pixel format 0x1100025 is not supported"), std::string::npos)
        << e.what();
  }
}

TEST(PixelFormat, DisparityIsScaledAndInvalidBecomesNan) {
  const std::vector<std::uint16_t> px = {512, 0, 65535};
  const RawImage image{px.data(), px.size() * 2, 3, 1, pfnc::kCoord3D_C16};
  const cv::Mat d = to_disparity(image, 256, 0);
  ASSERT_EQ(d.type(), CV_32FC1);
  EXPECT_FLOAT_EQ(d.at<float>(0, 0), 2.0f);
  EXPECT_TRUE(std::isnan(d.at<float>(0, 1)));
  EXPECT_FLOAT_EQ(d.at<float>(0, 2), 65535.0f / 256);
  EXPECT_THROW(to_disparity(RawImage{px.data(), 6, 3, 1, pfnc::kMono8}, 256, 0), std::invalid_argument);
}

}  // namespace
}  // namespace probeless::drivers
