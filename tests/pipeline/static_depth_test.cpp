#include "pipeline/static_depth.hpp"

#include "probeless/geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace probeless;

namespace {
TimePoint at(double s) { return TimePoint{} + std::chrono::nanoseconds(static_cast<long long>(s * 1e9)); }
}  // namespace

TEST(StaticDepth, PassingObjectLeavesTheBackground) {
  StaticDepthModel model;
  cv::Mat bg(4, 4, CV_32F, cv::Scalar(10.0f));
  model.update(bg, at(0));
  cv::Mat with_person = bg.clone();
  with_person.at<float>(1, 1) = 2.0f;  // someone walks in front
  for (int i = 1; i <= 10; ++i) model.update(with_person, at(i * 0.25));
  EXPECT_NEAR(model.depth().at<float>(1, 1), 10.0f, 1e-3);  // shorter than settle_s: still background
  EXPECT_NEAR(model.depth().at<float>(0, 0), 10.0f, 1e-3);
}

TEST(StaticDepth, RevealedBackgroundIsAdoptedQuickly) {
  StaticDepthModel model;
  cv::Mat first(2, 2, CV_32F, cv::Scalar(10.0f));
  first.at<float>(0, 0) = 2.0f;  // the first frame had a person at (0, 0)
  model.update(first, at(0));
  cv::Mat bg(2, 2, CV_32F, cv::Scalar(10.0f));
  model.update(bg, at(0.25));
  EXPECT_NEAR(model.depth().at<float>(0, 0), 2.0f, 1e-3);  // one frame is not enough
  model.update(bg, at(0.5));
  EXPECT_NEAR(model.depth().at<float>(0, 0), 10.0f, 1e-3);
}

TEST(StaticDepth, LongStayingObjectBecomesStatic) {
  StaticDepthConfig cfg;
  cfg.settle_s = 5.0;
  StaticDepthModel model(cfg);
  cv::Mat bg(1, 1, CV_32F, cv::Scalar(10.0f));
  model.update(bg, at(0));
  cv::Mat car(1, 1, CV_32F, cv::Scalar(4.0f));
  for (int i = 1; i <= 30; ++i) model.update(car, at(i * 0.25));
  EXPECT_NEAR(model.depth().at<float>(0, 0), 4.0f, 1e-3);
}

TEST(StaticDepth, NaNMeasurementsKeepKnownDepthAndSizeChangeRestarts) {
  StaticDepthModel model;
  cv::Mat bg(2, 2, CV_32F, cv::Scalar(10.0f));
  model.update(bg, at(0));
  cv::Mat holes(2, 2, CV_32F, cv::Scalar(NAN));
  model.update(holes, at(0.25));
  EXPECT_NEAR(model.depth().at<float>(1, 1), 10.0f, 1e-3);
  cv::Mat bigger(3, 3, CV_32F, cv::Scalar(7.0f));
  EXPECT_EQ(model.update(bigger, at(0.5)).size(), cv::Size(3, 3));
  EXPECT_NEAR(model.depth().at<float>(2, 2), 7.0f, 1e-3);
}

namespace {

// Bit for bit: NaN where either is NaN, else the same float.
bool same_bits(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      const float u = a.at<float>(y, x), v = b.at<float>(y, x);
      if (!(std::isnan(u) && std::isnan(v)) && u != v) return false;
    }
  return true;
}

CameraIntrinsics camera() {
  CameraIntrinsics c;
  c.fx = c.fy = 492.75;
  c.cx = 1.5;
  c.cy = 1.5;
  c.baseline_m = 0.12;
  return c;
}

}  // namespace

TEST(StaticDepth, DisparityFollowsTheStaticDepthPixelByPixel) {
  const CameraIntrinsics cam = camera();
  StaticDepthModel model({}, cam.fx * cam.baseline_m);
  cv::Mat first(4, 4, CV_32F, cv::Scalar(10.0f));
  first.at<float>(0, 0) = NAN;   // unknown at first, measured later
  first.at<float>(0, 1) = 2.0f;  // a person in the first frame, then the background
  first.at<float>(0, 2) = 0.0f;  // no positive depth: NaN disparity
  model.update(first, at(0));
  EXPECT_TRUE(same_bits(model.disparity(), disparity_from_depth(model.depth(), cam)));
  EXPECT_TRUE(std::isnan(model.disparity().at<float>(0, 0)));
  EXPECT_TRUE(std::isnan(model.disparity().at<float>(0, 2)));
  // Frames with noise (the running mean moves most pixels), a hole, the
  // person gone (revealed after two frames), someone passing in front.
  for (int i = 1; i <= 6; ++i) {
    cv::Mat now(4, 4, CV_32F, cv::Scalar(10.0f + 0.01f * static_cast<float>(i % 3)));
    now.at<float>(3, 3) = NAN;
    if (i == 4) now.at<float>(2, 2) = 1.0f;
    model.update(now, at(0.25 * i));
    ASSERT_TRUE(same_bits(model.disparity(), disparity_from_depth(model.depth(), cam))) << "frame " << i;
  }
  EXPECT_FLOAT_EQ(model.disparity().at<float>(0, 1),
                  static_cast<float>(cam.fx * cam.baseline_m / model.depth().at<float>(0, 1)));
  EXPECT_NEAR(model.depth().at<float>(0, 1), 10.0f, 0.02f);  // the background, revealed
  EXPECT_FALSE(std::isnan(model.disparity().at<float>(0, 0)));
}

TEST(StaticDepth, NoDisparityWithoutAScaleOrAfterReset) {
  StaticDepthModel plain;
  cv::Mat bg(2, 2, CV_32F, cv::Scalar(10.0f));
  plain.update(bg, at(0));
  EXPECT_TRUE(plain.disparity().empty());
  StaticDepthModel model({}, 59.13);
  model.update(bg, at(0));
  EXPECT_FLOAT_EQ(model.disparity().at<float>(1, 1), 5.913f);
  model.reset();
  EXPECT_TRUE(model.disparity().empty());
  cv::Mat bigger(3, 3, CV_32F, cv::Scalar(5.0f));
  model.update(bigger, at(1));
  EXPECT_EQ(model.disparity().size(), cv::Size(3, 3));
  EXPECT_FLOAT_EQ(model.disparity().at<float>(2, 2), 11.826f);
}
