#include "pipeline/static_depth.hpp"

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
