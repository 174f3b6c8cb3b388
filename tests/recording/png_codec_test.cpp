#include "recording/png_codec.hpp"

#include "probeless/error.hpp"
#include "probeless/image_file.hpp"
#include "recording/png_file.hpp"
#include "test_support.hpp"

#include <gmock/gmock.h>
#include <opencv2/imgproc.hpp>

#include <fstream>
#include <functional>

namespace probeless {
namespace {

using ::testing::HasSubstr;

cv::Mat noise(int type, int seed) {
  cv::Mat m(23, 41, type);  // odd sizes
  cv::RNG(seed).fill(m, cv::RNG::UNIFORM, 0, CV_MAT_DEPTH(type) == CV_16U ? 65536 : 256);
  return m;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(PngCodec, EveryDepthAndChannelCountReadsBackExactly) {
  for (int depth : {CV_8U, CV_16U})
    for (int channels : {1, 3, 4}) {
      const cv::Mat image = noise(CV_MAKETYPE(depth, channels), depth * 10 + channels);
      const cv::Mat back = decode_png(encode_png(image, "x.png"), "x.png");
      ASSERT_EQ(back.type(), image.type()) << depth << " " << channels;
      EXPECT_EQ(cv::norm(back, image, cv::NORM_INF), 0) << depth << " " << channels;
    }
}

TEST(PngCodec, FilesHoldRgbWhileImagesInMemoryAreBgr) {
  test::TempDir tmp;
  // The recording writer takes RGB and stores it as is: read_png gives BGR.
  cv::Mat rgb(4, 5, CV_8UC3, cv::Scalar(200, 100, 7));
  write_png_file(tmp.path() / "rgb.png", rgb, 1, false);
  EXPECT_EQ(read_png(tmp.path() / "rgb.png").at<cv::Vec3b>(2, 2), cv::Vec3b(7, 100, 200));
  // write_png takes BGR: the recording reader's RGB decode sees it reversed.
  write_png(tmp.path() / "bgr.png", rgb);
  std::ifstream in(tmp.path() / "bgr.png", std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  std::string why;
  const cv::Mat decoded = decode_png_pixels(bytes, PngPixels::AsStored, ChannelOrder::Rgb, why);
  EXPECT_EQ(decoded.at<cv::Vec3b>(1, 1), cv::Vec3b(7, 100, 200)) << why;
}

TEST(PngCodec, GreyAndColourConversions) {
  cv::Mat bgr(3, 3, CV_8UC3, cv::Scalar(50, 100, 200));  // B, G, R
  const cv::Mat grey = decode_png(encode_png(bgr, "c.png"), "c.png", PngPixels::Grey8);
  ASSERT_EQ(grey.type(), CV_8UC1);
  EXPECT_NEAR(grey.at<std::uint8_t>(1, 1), 0.299 * 200 + 0.587 * 100 + 0.114 * 50, 1.0);

  const cv::Mat grey16(3, 3, CV_16UC1, cv::Scalar(0x1234));
  EXPECT_EQ(decode_png(encode_png(grey16, "g.png"), "g.png", PngPixels::Grey8).at<std::uint8_t>(0, 0), 0x12);
  const cv::Mat colour = decode_png(encode_png(grey16, "g.png"), "g.png", PngPixels::Colour8);
  ASSERT_EQ(colour.type(), CV_8UC3);
  EXPECT_EQ(colour.at<cv::Vec3b>(2, 2), cv::Vec3b(0x12, 0x12, 0x12));

  const cv::Mat bgra(3, 3, CV_16UC4, cv::Scalar(0x0100, 0x0200, 0x0300, 0x0400));
  const cv::Mat no_alpha = decode_png(encode_png(bgra, "a.png"), "a.png", PngPixels::Colour8);
  ASSERT_EQ(no_alpha.type(), CV_8UC3);
  EXPECT_EQ(no_alpha.at<cv::Vec3b>(0, 0), cv::Vec3b(1, 2, 3));
}

TEST(PngCodec, ErrorsNameTheFileAndTheReason) {
  test::TempDir tmp;
  EXPECT_THAT(error_of([&] { read_png(tmp.path() / "absent.png"); }),
              HasSubstr((tmp.path() / "absent.png").string() + ": cannot open image"));
  const std::vector<std::uint8_t> text = {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd'};
  EXPECT_THAT(error_of([&] { decode_png(text, "t.png"); }),
              HasSubstr("t.png: cannot decode PNG: not a PNG file"));
  std::vector<std::uint8_t> cut = encode_png(noise(CV_8UC3, 1), "n.png");
  cut.resize(cut.size() / 2);
  EXPECT_THAT(error_of([&] { decode_png(cut, "n.png"); }), HasSubstr("n.png: cannot decode PNG: "));
  std::vector<std::uint8_t> bad_crc = encode_png(noise(CV_8UC1, 2), "n.png");
  bad_crc[30] ^= 0xff;  // inside IHDR: its CRC no longer matches
  EXPECT_THAT(error_of([&] { decode_png(bad_crc, "crc.png"); }), HasSubstr("crc.png: cannot decode PNG: "));
  EXPECT_THAT(error_of([&] { encode_png(cv::Mat(2, 2, CV_32FC1), "f.png"); }),
              HasSubstr("f.png: cannot encode PNG"));
  EXPECT_THAT(error_of([&] { encode_png(cv::Mat(2, 2, CV_8UC2), "two.png"); }), HasSubstr("two.png"));
  EXPECT_THAT(error_of([&] { write_png(tmp.path() / "no" / "dir.png", noise(CV_8UC1, 3)); }),
              HasSubstr("dir.png: cannot write image: No such file or directory"));
}

TEST(PngCodec, ReadColourImageTakesPngAndJpeg) {
  test::TempDir tmp;
  const cv::Mat bgr(16, 16, CV_8UC3, cv::Scalar(30, 90, 180));
  write_png(tmp.path() / "a.png", bgr);
  EXPECT_EQ(read_colour_image(tmp.path() / "a.png").at<cv::Vec3b>(5, 5), cv::Vec3b(30, 90, 180));
  const std::vector<std::uint8_t> jpeg = encode_jpeg(bgr, 95, "a.jpg");
  std::ofstream(tmp.path() / "a.jpg", std::ios::binary)
      .write(reinterpret_cast<const char*>(jpeg.data()), static_cast<std::streamsize>(jpeg.size()));
  const cv::Mat back = read_colour_image(tmp.path() / "a.jpg");
  ASSERT_EQ(back.type(), CV_8UC3);
  EXPECT_LE(cv::norm(back, bgr, cv::NORM_INF), 3);
}

}  // namespace
}  // namespace probeless
