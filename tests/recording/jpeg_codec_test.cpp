#include "probeless/error.hpp"
#include "probeless/image_file.hpp"

#include <gmock/gmock.h>
#include <opencv2/imgproc.hpp>

namespace probeless {
namespace {

using ::testing::HasSubstr;

// A smooth gradient (JPEG's favourable case) with a blue-heavy colour.
cv::Mat gradient() {
  cv::Mat m(48, 64, CV_8UC3);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x)
      m.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(150 + x), static_cast<uchar>(2 * y), 40);
  return m;
}

TEST(JpegCodec, RoundTripKeepsSizeChannelOrderAndValues) {
  const cv::Mat bgr = gradient();
  const cv::Mat back = decode_jpeg(encode_jpeg(bgr, 95, "g.jpg"), "g.jpg");
  ASSERT_EQ(back.type(), CV_8UC3);
  ASSERT_EQ(back.size(), bgr.size());
  cv::Mat diff;
  cv::absdiff(back, bgr, diff);
  const cv::Scalar mean = cv::mean(diff);
  for (int c = 0; c < 3; ++c) EXPECT_LT(mean[c], 2.0) << c;
  EXPECT_GT(back.at<cv::Vec3b>(20, 30)[0], back.at<cv::Vec3b>(20, 30)[2] + 100);  // still blue first
}

TEST(JpegCodec, LowerQualityIsSmaller) {
  const cv::Mat bgr = gradient();
  EXPECT_LT(encode_jpeg(bgr, 20, "g.jpg").size(), encode_jpeg(bgr, 95, "g.jpg").size());
}

TEST(JpegCodec, GreyEncodesAndDecodesAsBgr) {
  const cv::Mat grey(16, 16, CV_8UC1, cv::Scalar(120));
  const cv::Mat back = decode_jpeg(encode_jpeg(grey, 90, "grey.jpg"), "grey.jpg");
  ASSERT_EQ(back.type(), CV_8UC3);
  const cv::Vec3b v = back.at<cv::Vec3b>(8, 8);
  EXPECT_NEAR(v[0], 120, 2);
  EXPECT_EQ(v[0], v[1]);
  EXPECT_EQ(v[1], v[2]);
}

TEST(JpegCodec, BadInputIsAnErrorNamingIt) {
  auto error_of = [](auto f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::vector<std::uint8_t> garbage = {1, 2, 3, 4, 5, 6, 7, 8};
  EXPECT_THAT(error_of([&] { decode_jpeg(garbage, "cam0"); }), HasSubstr("cam0: cannot decode JPEG: "));
  EXPECT_THAT(error_of([&] { decode_jpeg({}, "cam0"); }), HasSubstr("cam0: cannot decode JPEG: no bytes"));
  std::vector<std::uint8_t> cut = encode_jpeg(gradient(), 90, "g.jpg");
  cut.resize(20);  // inside the headers
  EXPECT_THAT(error_of([&] { decode_jpeg(cut, "cut.jpg"); }), HasSubstr("cut.jpg: cannot decode JPEG: "));
  EXPECT_THAT(error_of([&] { encode_jpeg(cv::Mat(4, 4, CV_16UC3), 90, "deep.jpg"); }),
              HasSubstr("deep.jpg: cannot encode JPEG"));
}

}  // namespace
}  // namespace probeless
