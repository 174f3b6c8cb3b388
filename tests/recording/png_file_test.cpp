#include "recording/png_file.hpp"

#include "probeless/error.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include "probeless/image_file.hpp"

namespace probeless {
namespace {

cv::Mat noise(int type, int seed) {
  cv::Mat m(37, 53, type);  // odd sizes: rows are not a multiple of anything
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, type == CV_16UC1 ? 65536 : 256);
  return m;
}

TEST(PngFile, RgbViewsReadBackExactlyAtEveryLevel) {
  test::TempDir tmp;
  const cv::Mat rgb = noise(CV_8UC3, 1);
  for (int level : {0, 1, 6, 9}) {
    const auto path = tmp.path() / ("v" + std::to_string(level) + ".png");
    write_png_file(path, rgb, level, level == 0);
    cv::Mat back = probeless::read_png(path);
    ASSERT_EQ(back.type(), CV_8UC3) << level;
    cv::cvtColor(back, back, cv::COLOR_BGR2RGB);  // OpenCV reads BGR: the file holds RGB
    EXPECT_EQ(cv::norm(back, rgb, cv::NORM_INF), 0) << level;
  }
}

TEST(PngFile, SixteenBitGreyAndRgbReadBackExactly) {
  test::TempDir tmp;
  const cv::Mat grey = noise(CV_16UC1, 2);
  write_png_file(tmp.path() / "d.png", grey, 0, true);
  const cv::Mat back = probeless::read_png(tmp.path() / "d.png");
  ASSERT_EQ(back.type(), CV_16UC1);
  EXPECT_EQ(cv::norm(back, grey, cv::NORM_INF), 0);
  const cv::Mat rgb = noise(CV_16UC3, 6);
  write_png_file(tmp.path() / "c.png", rgb, 1, false);
  cv::Mat rgb_back = probeless::read_png(tmp.path() / "c.png");
  ASSERT_EQ(rgb_back.type(), CV_16UC3);
  cv::cvtColor(rgb_back, rgb_back, cv::COLOR_BGR2RGB);
  EXPECT_EQ(cv::norm(rgb_back, rgb, cv::NORM_INF), 0);
}

// Level 0 stores: a flat image is not made smaller, which any compression would.
TEST(PngFile, LevelZeroStoresTheRows) {
  test::TempDir tmp;
  const cv::Mat flat(40, 50, CV_8UC3, cv::Scalar(7, 8, 9));
  write_png_file(tmp.path() / "0.png", flat, 0, false);
  write_png_file(tmp.path() / "1.png", flat, 1, false);
  EXPECT_GE(std::filesystem::file_size(tmp.path() / "0.png"), 40u * 50u * 3u);
  EXPECT_LT(std::filesystem::file_size(tmp.path() / "1.png"), 40u * 50u * 3u / 10);
}

TEST(PngFile, ARoiIsWrittenAsItsOwnPixels) {
  test::TempDir tmp;
  const cv::Mat big = noise(CV_8UC3, 3);
  const cv::Mat roi = big(cv::Rect(5, 4, 20, 10));
  write_png_file(tmp.path() / "r.png", roi, 0, false);
  cv::Mat back = probeless::read_png(tmp.path() / "r.png");
  cv::cvtColor(back, back, cv::COLOR_BGR2RGB);
  EXPECT_EQ(cv::norm(back, roi, cv::NORM_INF), 0);
}

TEST(PngFile, ErrorsNameThePath) {
  test::TempDir tmp;
  const auto nowhere = tmp.path() / "missing" / "x.png";
  try {
    write_png_file(nowhere, noise(CV_8UC3, 4), 0, true);
    FAIL() << "wrote";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), nowhere.string());
    EXPECT_NE(std::string(e.what()).find("cannot write image: No such file or directory"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(write_png_file(tmp.path() / "f.png", cv::Mat(4, 4, CV_32FC1, cv::Scalar(0)), 0, false),
               InputError);
}

// A full disk: /dev/full takes the open and fails every write.
TEST(PngFile, AFullDiskIsAnError) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  try {
    write_png_file("/dev/full", noise(CV_8UC3, 5), 0, false);
    FAIL() << "wrote";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace probeless
