#include "probeless/error.hpp"
#include "probeless/geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless {
namespace {

TEST(GeometryMetrics, DisparityBadPixelsAndDensity) {
  cv::Mat truth(1, 4, CV_32F, cv::Scalar(2.0f));  // fx*B = 20 -> truth disparity 10
  truth.at<float>(0, 3) = NAN;                    // no truth here
  cv::Mat est = (cv::Mat_<float>(1, 4) << 10.5f, 13.0f, NAN, 1.0f);
  const auto s = disparity_bad_pct_and_density(est, truth, 100, 0.2, 2.0);
  EXPECT_EQ(s.truth_pixels, 3u);
  EXPECT_NEAR(s.density, 2.0 / 3.0, 1e-9);
  EXPECT_NEAR(s.bad_pct, 50.0, 1e-9);
  EXPECT_THROW(disparity_bad_pct_and_density(est, cv::Mat(2, 2, CV_32F), 100, 0.2), InputError);
}

TEST(GeometryMetrics, NormalMedianAndVskyMae) {
  cv::Mat a(1, 3, CV_32FC3, cv::Scalar(0, 0, 1)), b = a.clone();
  b.at<cv::Vec3f>(0, 1) = cv::Vec3f(1, 0, 0);  // 90 degrees off
  b.at<cv::Vec3f>(0, 2) = cv::Vec3f(0, std::sin(0.1f), std::cos(0.1f));
  EXPECT_NEAR(normal_median_error_deg(a, b), 0.1 * 180 / CV_PI, 1e-3);
  cv::Mat v1 = (cv::Mat_<float>(1, 3) << 0.5f, 1.0f, NAN), v2 = (cv::Mat_<float>(1, 3) << 0.6f, 1.0f, 0.3f);
  EXPECT_NEAR(vsky_mae(v1, v2), 0.05, 1e-6);
  EXPECT_TRUE(std::isnan(vsky_mae(v1(cv::Rect(2, 0, 1, 1)), v2(cv::Rect(2, 0, 1, 1)))));
}

TEST(GeometryMetrics, TruthDecoders) {
  cv::Mat mm = (cv::Mat_<std::uint16_t>(1, 2) << 0, 2500);
  const cv::Mat d = decode_truth_depth_mm(mm);
  EXPECT_TRUE(std::isnan(d.at<float>(0, 0)));
  EXPECT_FLOAT_EQ(d.at<float>(0, 1), 2.5f);
  // File order E, N, U; read_png gives B, G, R = U, N, E.
  cv::Mat n(1, 2, CV_16UC3, cv::Scalar(0, 0, 0));
  n.at<cv::Vec<std::uint16_t, 3>>(0, 1) = {65535, 32768, 32768};  // U = +1
  const cv::Mat nn = decode_truth_normal(n);
  EXPECT_TRUE(std::isnan(nn.at<cv::Vec3f>(0, 0)[0]));
  EXPECT_NEAR(nn.at<cv::Vec3f>(0, 1)[2], 1.0, 1e-4);
  EXPECT_NEAR(decode_truth_vsky(cv::Mat(1, 1, CV_16U, cv::Scalar(65535))).at<float>(0, 0), 1.0, 1e-6);
  EXPECT_THROW(decode_truth_normal(mm), InputError);
}

}  // namespace
}  // namespace probeless
