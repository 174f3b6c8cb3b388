#include "recording/frame_image.hpp"
#include "probeless/error.hpp"

#include <gmock/gmock.h>
#include "probeless/image_file.hpp"

#include <string>
#include <vector>

using namespace probeless;
using ::testing::HasSubstr;

namespace {

const ImageOrigin kOrigin{"rec/left/000001.png", "rec/frames.jsonl:2"};

CameraIntrinsics camera(int width, int height) {
  CameraIntrinsics c;
  c.width = width;
  c.height = height;
  return c;
}

std::string encode(const cv::Mat& image) {
  const std::vector<std::uint8_t> bytes = encode_png(image, "test image");
  return {bytes.begin(), bytes.end()};
}

std::string encode_as_jpeg(const cv::Mat& image) {
  const std::vector<std::uint8_t> bytes = encode_jpeg(image, 90, "test image");
  return {bytes.begin(), bytes.end()};
}

template <class Decode>
std::string error_of(Decode decode) {
  try {
    decode();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(DecodeColourImage, GivesRgbInTheStoredDepth) {
  cv::Mat bgr(6, 8, CV_8UC3, cv::Scalar(10, 20, 30));
  const cv::Mat rgb = decode_colour_image(encode(bgr), camera(8, 6), kOrigin);
  ASSERT_EQ(rgb.type(), CV_8UC3);
  EXPECT_EQ(rgb.at<cv::Vec3b>(2, 3), cv::Vec3b(30, 20, 10));

  cv::Mat bgr16(6, 8, CV_16UC3, cv::Scalar(1000, 2000, 3000));
  const cv::Mat rgb16 = decode_colour_image(encode(bgr16), camera(8, 6), kOrigin);
  ASSERT_EQ(rgb16.type(), CV_16UC3);
  EXPECT_EQ(rgb16.at<cv::Vec3w>(0, 0), cv::Vec3w(3000, 2000, 1000));
}

TEST(DecodeColourImage, GreyAndAlphaBecomeRgb) {
  const cv::Mat grey(6, 8, CV_8UC1, cv::Scalar(77));
  EXPECT_EQ(decode_colour_image(encode(grey), camera(8, 6), kOrigin).at<cv::Vec3b>(1, 1),
            cv::Vec3b(77, 77, 77));
  const cv::Mat bgra(6, 8, CV_8UC4, cv::Scalar(1, 2, 3, 4));
  EXPECT_EQ(decode_colour_image(encode(bgra), camera(8, 6), kOrigin).at<cv::Vec3b>(1, 1), cv::Vec3b(3, 2, 1));
}

TEST(DecodeColourImage, NonPngAndCorruptBytesNameTheImageAndItsLine) {
  const std::string expected =
      "rec/left/000001.png: unreadable or corrupt image (referenced from rec/frames.jsonl:2)";
  EXPECT_THAT(error_of([] { decode_colour_image("not a png at all", camera(8, 6), kOrigin); }),
              HasSubstr(expected + ": not a PNG file"));
  const cv::Mat bgr(6, 8, CV_8UC3, cv::Scalar(1, 2, 3));
  EXPECT_THAT(error_of([&] { decode_colour_image(encode_as_jpeg(bgr), camera(8, 6), kOrigin); }),
              HasSubstr("not a PNG file"));
  std::string png = encode(bgr);
  png.resize(png.size() - 20);  // cut into the image data
  EXPECT_THAT(error_of([&] { decode_colour_image(png, camera(8, 6), kOrigin); }), HasSubstr(expected));
}

// The size comes from the PNG header: a header claiming a huge image is
// rejected before the decoder allocates anything for it.
TEST(DecodeColourImage, SizeIsCheckedFromTheHeaderBeforeDecoding) {
  const cv::Mat bgr(6, 9, CV_8UC3, cv::Scalar(1, 2, 3));
  EXPECT_THAT(error_of([&] { decode_colour_image(encode(bgr), camera(8, 6), kOrigin); }),
              HasSubstr("rec/left/000001.png: image is 9x6, recording.json says 8x6"));
  std::string huge = encode(cv::Mat(6, 8, CV_8UC3, cv::Scalar::all(0)));
  for (int i = 16; i < 24; ++i) huge[static_cast<std::size_t>(i)] = '\x7f';  // width, height ~ 2^31
  EXPECT_THAT(error_of([&] { decode_colour_image(huge, camera(8, 6), kOrigin); }),
              HasSubstr("image is 2139062143x2139062143"));
}

TEST(DecodeDisparityImage, ScalesAndMarksInvalidPixels) {
  cv::Mat raw(6, 8, CV_16UC1, cv::Scalar(256 * 4));
  raw.at<std::uint16_t>(0, 0) = 0;
  const cv::Mat d = decode_disparity_image(encode(raw), camera(8, 6), DisparityEncoding{256.0, 0}, kOrigin);
  ASSERT_EQ(d.type(), CV_32FC1);
  EXPECT_TRUE(std::isnan(d.at<float>(0, 0)));
  EXPECT_FLOAT_EQ(d.at<float>(3, 4), 4.0f);
}

TEST(DecodeDisparityImage, MustBeSixteenBitSingleChannelAtTheCameraSize) {
  const DisparityEncoding enc{256.0, 0};
  const cv::Mat eight(6, 8, CV_8UC1, cv::Scalar(4));
  EXPECT_THAT(error_of([&] { decode_disparity_image(encode(eight), camera(8, 6), enc, kOrigin); }),
              HasSubstr("disparity must be a 16-bit single-channel PNG"));
  const cv::Mat small(5, 8, CV_16UC1, cv::Scalar(4));
  EXPECT_THAT(error_of([&] { decode_disparity_image(encode(small), camera(8, 6), enc, kOrigin); }),
              HasSubstr("disparity image is 8x5, recording.json says 8x6"));
}
