#include "probeless/shadow.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include "probeless/image_file.hpp"

namespace probeless {
namespace {

TEST(DebugImages, WritesMasksAndColourCodedClasses) {
  test::TempDir dir;
  ShadowFrameResult r;
  r.compared = true;
  r.verified = cv::Mat::zeros(10, 12, CV_8UC1);
  r.moving = cv::Mat::zeros(10, 12, CV_8UC1);
  r.candidates = cv::Mat::zeros(10, 12, CV_8UC1);
  r.classification = cv::Mat::zeros(10, 12, CV_8UC1);
  r.verified.at<std::uint8_t>(2, 3) = 255;
  r.classification.at<std::uint8_t>(2, 3) = static_cast<std::uint8_t>(ShadowPixelClass::kVerified);
  r.classification.at<std::uint8_t>(5, 5) = static_cast<std::uint8_t>(ShadowPixelClass::kGrey);
  write_debug_images(r, dir.path() / "dbg", 7);
  const cv::Mat v = probeless::read_png(dir.path() / "dbg" / "shadow_000007_verified.png");
  ASSERT_FALSE(v.empty());
  EXPECT_EQ(v.at<std::uint8_t>(2, 3), 255);
  EXPECT_EQ(cv::countNonZero(v), 1);
  const cv::Mat c =
      probeless::read_png(dir.path() / "dbg" / "shadow_000007_classes.png", probeless::PngPixels::Colour8);
  ASSERT_FALSE(c.empty());
  EXPECT_EQ(c.at<cv::Vec3b>(2, 3), cv::Vec3b(0, 255, 0));    // verified: green
  EXPECT_EQ(c.at<cv::Vec3b>(5, 5), cv::Vec3b(255, 255, 0));  // grey: cyan (BGR)
  EXPECT_EQ(c.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "dbg" / "shadow_000007_moving.png"));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "dbg" / "shadow_000007_candidates.png"));
}

TEST(DebugImages, UnwritableDirectoryIsAnInputError) {
  test::TempDir dir;
  ShadowFrameResult r;
  r.compared = true;
  r.verified = r.moving = r.candidates = r.classification = cv::Mat::zeros(4, 4, CV_8UC1);
  const auto file = dir.path() / "a_file";
  std::FILE* f = std::fopen(file.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fclose(f);
  EXPECT_THROW(write_debug_images(r, file / "sub", 0), InputError);
}

}  // namespace
}  // namespace probeless
