#include "geometry/hemisphere_marcher.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace probeless {
namespace {

// A tilted plane's depth: its inverse depth is affine in the pixel, 1/Z = a + b x + c y.
cv::Mat plane_depth(cv::Size size, float sigma_q, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, sigma_q);
  cv::Mat d(size, CV_32F);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      d.at<float>(y, x) = 1.0f / (0.2f + 0.0005f * x + 0.001f * y + (sigma_q > 0 ? noise(rng) : 0.0f));
  return d;
}

TEST(HemisphereMarcher, DepthNoiseIsZeroOnAPlane) {
  const cv::Mat n = hemisphere::depth_noise_m(plane_depth({64, 48}, 0, 1));
  for (int y = 2; y < 46; ++y)
    for (int x = 2; x < 62; ++x) EXPECT_NEAR(n.at<float>(y, x), 0.0f, 1e-4f) << x << "," << y;
}

TEST(HemisphereMarcher, DepthNoiseIsZSquaredTimesTheInverseDepthNoise) {
  const float sigma_q = 0.002f;  // 1/m
  const cv::Mat d = plane_depth({96, 96}, sigma_q, 7), n = hemisphere::depth_noise_m(d);
  // Averaged over the map, sigma_Z / Z^2 recovers sigma_q (the smaller of two
  // estimates biases it low by a few per cent).
  double sum = 0;
  int count = 0;
  for (int y = 4; y < 92; ++y)
    for (int x = 4; x < 92; ++x) {
      const float z = d.at<float>(y, x);
      sum += n.at<float>(y, x) / (z * z);
      ++count;
    }
  EXPECT_NEAR(sum / count, sigma_q, 0.15 * sigma_q);
}

TEST(HemisphereMarcher, ASilhouetteEdgeIsNotDepthNoise) {
  // A noise-free step in depth along x (an object's vertical edge): the
  // vertical second differences are zero beside it, so no noise is read there.
  cv::Mat d(32, 32, CV_32F, cv::Scalar(8.0f));
  d.colRange(16, 32).setTo(2.0f);
  const cv::Mat n = hemisphere::depth_noise_m(d);
  for (int y = 3; y < 29; ++y)
    for (int x = 13; x < 19; ++x) EXPECT_NEAR(n.at<float>(y, x), 0.0f, 1e-5f) << x << "," << y;
}

TEST(HemisphereMarcher, MissingDepthGivesNaNNoise) {
  cv::Mat d(16, 16, CV_32F, cv::Scalar(NAN));
  const cv::Mat n = hemisphere::depth_noise_m(d);
  EXPECT_TRUE(std::isnan(n.at<float>(8, 8)));
}

}  // namespace
}  // namespace probeless
