#include "probeless/shadow.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless {
namespace {

TEST(ShadowMetrics, PoolsCountsOverFrames) {
  ShadowMaskAccumulator acc;
  cv::Mat v = cv::Mat::zeros(4, 4, CV_8UC1), t = cv::Mat::zeros(4, 4, CV_8UC1);
  v(cv::Rect(0, 0, 2, 2)).setTo(255);  // 4 predicted
  t(cv::Rect(1, 0, 2, 2)).setTo(255);  // 4 true, 2 overlap
  acc.add(v, t);
  acc.add(v, v);  // 4 more true positives
  EXPECT_EQ(acc.scores().true_positives, 6);
  EXPECT_EQ(acc.scores().false_positives, 2);
  EXPECT_EQ(acc.scores().false_negatives, 2);
  EXPECT_DOUBLE_EQ(acc.scores().precision(), 0.75);
  EXPECT_DOUBLE_EQ(acc.scores().recall(), 0.75);
}

TEST(ShadowMetrics, ExcludedPixelsAreNotScored) {
  ShadowMaskAccumulator acc;
  cv::Mat v = cv::Mat::zeros(4, 4, CV_8UC1), t = cv::Mat::zeros(4, 4, CV_8UC1),
          ex = cv::Mat::zeros(4, 4, CV_8UC1);
  v.at<std::uint8_t>(0, 0) = 255;  // false positive, excluded
  t.at<std::uint8_t>(3, 3) = 255;  // false negative, kept
  ex.at<std::uint8_t>(0, 0) = 255;
  acc.add(v, t, ex);
  EXPECT_EQ(acc.scores().false_positives, 0);
  EXPECT_EQ(acc.scores().false_negatives, 1);
  EXPECT_TRUE(std::isnan(acc.scores().precision()));
  EXPECT_DOUBLE_EQ(acc.scores().recall(), 0.0);
}

TEST(ShadowMetrics, WetFalsePositiveRate) {
  cv::Mat v = cv::Mat::zeros(4, 4, CV_8UC1), wet = cv::Mat::zeros(4, 4, CV_8UC1);
  wet(cv::Rect(0, 0, 4, 1)).setTo(255);
  v.at<std::uint8_t>(0, 1) = 255;
  EXPECT_DOUBLE_EQ(wet_false_positive_rate(v, wet), 0.25);
  EXPECT_TRUE(std::isnan(wet_false_positive_rate(v, cv::Mat::zeros(4, 4, CV_8UC1))));
}

TEST(ShadowMetrics, MismatchedMasksAreInputErrors) {
  ShadowMaskAccumulator acc;
  EXPECT_THROW(acc.add(cv::Mat::zeros(4, 4, CV_8UC1), cv::Mat::zeros(3, 4, CV_8UC1)), InputError);
  EXPECT_THROW(acc.add(cv::Mat::zeros(4, 4, CV_32F), cv::Mat::zeros(4, 4, CV_8UC1)), InputError);
  EXPECT_THROW(acc.add_wet(cv::Mat::zeros(4, 4, CV_8UC1), cv::Mat::zeros(4, 4, CV_16U)), InputError);
}

}  // namespace
}  // namespace probeless
