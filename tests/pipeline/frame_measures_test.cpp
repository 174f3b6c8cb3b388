// Frame checks, the exposure level and the visible ground's colour.
#include "pipeline/frame_measures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace probeless;

namespace {

Rig rig_of(int w, int h) {
  Rig r;
  r.camera.width = w;
  r.camera.height = h;
  return r;
}

Frame frame_of(int w, int h) {
  Frame f;
  f.index = 7;
  f.left = cv::Mat(h, w, CV_8UC3, cv::Scalar::all(100));
  f.right = f.left.clone();
  return f;
}

LinearImage uniform_linear(int w, int h, cv::Vec3f rgb) {
  return {cv::Mat(h, w, CV_32FC3, cv::Scalar(rgb[0], rgb[1], rgb[2])), cv::Mat::zeros(h, w, CV_8U)};
}

}  // namespace

TEST(CheckFrame, NamesTheFrameAndWhatIsWrong) {
  const Rig rig = rig_of(32, 24);
  EXPECT_EQ(check_frame(frame_of(32, 24), rig), "");
  EXPECT_NE(check_frame(frame_of(16, 24), rig).find("frame 7: image size differs"), std::string::npos);
  Frame no_right = frame_of(32, 24);
  no_right.right = cv::Mat();
  EXPECT_NE(check_frame(no_right, rig).find("missing left or right"), std::string::npos);
  Frame grey = frame_of(32, 24);
  grey.left = cv::Mat(24, 32, CV_8UC1, cv::Scalar(1));
  EXPECT_NE(check_frame(grey, rig).find("RGB"), std::string::npos);
  Frame bad_disp = frame_of(32, 24);
  bad_disp.disparity = cv::Mat(24, 32, CV_16S, cv::Scalar(0));
  EXPECT_NE(check_frame(bad_disp, rig).find("disparity must be CV_32F"), std::string::npos);
  Frame bad_pan = frame_of(32, 24);
  bad_pan.tilt_deg = INFINITY;
  EXPECT_NE(check_frame(bad_pan, rig).find("pan/tilt"), std::string::npos);
}

TEST(ExposureOf, IsTheMedianOfTheUsablePixels) {
  LinearImage img = uniform_linear(40, 40, {0.2f, 0.4f, 0.6f});
  // A bright block on an eighth of the usable pixels moves neither median.
  img.rgb(cv::Rect(0, 0, 10, 10)).setTo(cv::Scalar(5, 5, 5));
  // Flagged (saturated) pixels are not counted, however many.
  img.rgb(cv::Rect(20, 0, 20, 40)).setTo(cv::Scalar(9, 9, 9));
  img.flags(cv::Rect(20, 0, 20, 40)).setTo(1);
  const ExposureInput e = exposure_of(img);
  EXPECT_NEAR(e.level, 0.2126 * 0.2 + 0.7152 * 0.4 + 0.0722 * 0.6, 1e-6);
  EXPECT_NEAR(e.frame_median[2], 0.6, 1e-6);
}

TEST(ExposureOf, TheUpperMedianOfEachChannelOnTheSubsample) {
  // Only every 4th pixel of every 4th row counts: a 5 x 4 sample of a
  // 17 x 13 image (x, y = 0, 4, 8, 12, 16 and 0, 4, 8, 12), each sampled
  // pixel a distinct value; the others are set far off and must not count.
  LinearImage img = uniform_linear(17, 13, {100, 100, 100});
  std::vector<float> red;
  for (int y = 0; y < 13; y += 4)
    for (int x = 0; x < 17; x += 4) {
      const float v = static_cast<float>(x + 17 * y);
      img.rgb.at<cv::Vec3f>(y, x) = cv::Vec3f(v, 2 * v, 1000 - v);
      red.push_back(v);
    }
  std::sort(red.begin(), red.end());
  const float median = red[red.size() / 2];  // 20 values: the 11th smallest
  const ExposureInput e = exposure_of(img);
  EXPECT_FLOAT_EQ(static_cast<float>(e.frame_median[0]), median);
  EXPECT_FLOAT_EQ(static_cast<float>(e.frame_median[1]), 2 * median);
  EXPECT_FLOAT_EQ(static_cast<float>(e.frame_median[2]), 1000 - red[red.size() / 2 - 1]);  // reversed order
  EXPECT_FLOAT_EQ(static_cast<float>(e.level),
                  0.2126f * median + 0.7152f * 2 * median + 0.0722f * (1000 - median));
}

TEST(ExposureOf, AllFlaggedLeavesTheDefault) {
  LinearImage img = uniform_linear(8, 8, {1, 1, 1});
  img.flags.setTo(1);
  const ExposureInput e = exposure_of(img);
  EXPECT_TRUE(std::isnan(e.level));
  EXPECT_TRUE(std::isnan(e.frame_median[0]));
}

TEST(GroundMeanOf, AveragesOnlyPixelsFacingUp) {
  LinearImage img = uniform_linear(16, 16, {0.1f, 0.2f, 0.3f});
  img.rgb(cv::Rect(0, 0, 16, 8)).setTo(cv::Scalar(1, 1, 1));
  cv::Mat normals(16, 16, CV_32FC3, cv::Scalar(1, 0, 0));          // a wall facing east
  normals(cv::Rect(0, 8, 16, 8)).setTo(cv::Scalar(0, 0.2, 0.98));  // the ground below it
  const cv::Vec3d g = ground_mean_of(img, normals);
  EXPECT_NEAR(g[0], 0.1, 1e-6);
  EXPECT_NEAR(g[2], 0.3, 1e-6);
  normals.setTo(cv::Scalar(NAN, NAN, NAN));
  EXPECT_TRUE(std::isnan(ground_mean_of(img, normals)[0]));
}
