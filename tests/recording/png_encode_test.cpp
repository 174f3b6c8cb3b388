#include "recording/png_encode.hpp"

#include "recording/png_codec.hpp"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace probeless {
namespace {

void append(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}

void refuse(png_structp png, png_bytep, png_size_t) { png_error(png, "sink refused the bytes"); }

struct Encoded {
  bool ok = false;
  std::vector<std::uint8_t> bytes;
  PngError error;
};

Encoded encode(const cv::Mat& image, const PngWriteSettings& settings, png_rw_ptr write = append) {
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.rows));
  for (int y = 0; y < image.rows; ++y)
    rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(image.ptr(y));
  const PngRows layout{image.cols, image.rows, image.depth() == CV_16U ? 16 : 8,
                       image.channels() == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY, rows.data()};
  Encoded e;
  e.ok = encode_png_rows(layout, settings, write, &e.bytes, e.error);
  return e;
}

cv::Vec3b first_pixel_as_stored(const std::vector<std::uint8_t>& bytes) {
  std::string why;
  const cv::Mat m = decode_png_pixels(bytes, PngPixels::AsStored, ChannelOrder::Rgb, why);
  EXPECT_FALSE(m.empty()) << why;
  return m.empty() ? cv::Vec3b() : m.at<cv::Vec3b>(0, 0);
}

TEST(PngEncode, BgrSwapsTheColourChannelsOnlyWhenAsked) {
  const cv::Mat pixel(1, 1, CV_8UC3, cv::Scalar(10, 20, 30));
  const Encoded as_is = encode(pixel, {1, -1, -1, false});
  const Encoded swapped = encode(pixel, {1, -1, -1, true});
  ASSERT_TRUE(as_is.ok && swapped.ok);
  EXPECT_EQ(first_pixel_as_stored(as_is.bytes), cv::Vec3b(10, 20, 30));
  EXPECT_EQ(first_pixel_as_stored(swapped.bytes), cv::Vec3b(30, 20, 10));
}

TEST(PngEncode, SixteenBitValuesSurviveTheByteSwap) {
  cv::Mat grey(3, 5, CV_16UC1);
  cv::RNG(7).fill(grey, cv::RNG::UNIFORM, 0, 65536);
  const Encoded e = encode(grey, {6, -1, -1, false});
  ASSERT_TRUE(e.ok);
  std::string why;
  const cv::Mat back = decode_png_pixels(e.bytes, PngPixels::AsStored, ChannelOrder::Rgb, why);
  ASSERT_EQ(back.type(), CV_16UC1) << why;
  EXPECT_EQ(cv::norm(back, grey, cv::NORM_INF), 0.0);
}

TEST(PngEncode, TheLevelAndFilterAreApplied) {
  const cv::Mat flat(64, 64, CV_8UC1, cv::Scalar(90));
  const Encoded stored = encode(flat, {0, PNG_FILTER_NONE, -1, false});
  const Encoded packed = encode(flat, {9, -1, -1, false});
  ASSERT_TRUE(stored.ok && packed.ok);
  EXPECT_GT(stored.bytes.size(), 64u * 64u) << "level 0 stores every byte of the rows";
  EXPECT_LT(packed.bytes.size(), 500u) << "level 9 compresses a flat image";
}

TEST(PngEncode, ASinkErrorIsReportedNotThrown) {
  const cv::Mat pixel(1, 1, CV_8UC1, cv::Scalar(1));
  const Encoded e = encode(pixel, {1, -1, -1, false}, refuse);
  EXPECT_FALSE(e.ok);
  EXPECT_STREQ(e.error.message, "sink refused the bytes");
}

}  // namespace
}  // namespace probeless
