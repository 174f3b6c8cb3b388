#include "shadow/view_consistency.hpp"

#include "probeless/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace probeless::shadow {
namespace {

TEST(ViewsDisagree, ComparesTheTwoLogRatiosWithTheirNoise) {
  // Left and right darkened alike (0.3) on different textures: consistent.
  EXPECT_FALSE(views_disagree({0.3f, 1.0f, 0.06f, 0.2f}, 1e-4f, 5.0f));
  // Right darkened to 0.5 instead: log(0.3 / 0.5) = -0.51, beyond 5 x 0.01.
  EXPECT_TRUE(views_disagree({0.3f, 1.0f, 0.1f, 0.2f}, 1e-4f, 5.0f));
  // ... but within 5 sigma of a noise of 0.2 (variance 0.04).
  EXPECT_FALSE(views_disagree({0.3f, 1.0f, 0.1f, 0.2f}, 0.04f, 5.0f));
  // No evidence from non-positive values.
  EXPECT_FALSE(views_disagree({0.3f, 1.0f, 0.0f, 0.2f}, 1e-4f, 5.0f));
  EXPECT_FALSE(views_disagree({0.3f, 1.0f, 0.1f, -1.0f}, 1e-4f, 5.0f));
}

// The test as stated: the squared difference of the two log ratios against
// k^2 times its variance, a logarithm every time.
bool disagree_by_logarithm(const ViewPair& v, float variance, float k_sigma) {
  if (!(v.left_now > 0 && v.left_lit > 0 && v.right_now > 0 && v.right_lit > 0)) return false;
  const float diff = std::log((v.left_now * v.right_lit) / (v.left_lit * v.right_now));
  return diff * diff > k_sigma * k_sigma * variance;
}

TEST(ViewsDisagree, DecidesAsTheLogarithmAloneDoesNearTheLimitToo) {
  // Ratios spread around e^(+-k sigma), where the shortcut's bound and the
  // logarithm are closest, and far inside and outside; tiny and huge values.
  std::mt19937 rng(13);
  std::uniform_real_distribution<float> unit(0.05f, 1.0f), noise(-1.5f, 1.5f), log_var(-12.0f, 0.0f);
  int agree = 0, disagree = 0;
  for (int i = 0; i < 400000; ++i) {
    const float variance = std::exp(log_var(rng));
    const float k = 5.0f;
    const float log_ratio = noise(rng) * k * std::sqrt(variance);  // within 1.5 limits either way
    const float left_now = unit(rng), left_lit = unit(rng), right_lit = unit(rng);
    const float right_now = left_now * right_lit / (left_lit * std::exp(log_ratio));
    const ViewPair v{left_now, left_lit, right_now, right_lit};
    const bool want = disagree_by_logarithm(v, variance, k);
    ASSERT_EQ(views_disagree(v, variance, k), want) << i;
    (want ? disagree : agree) += 1;
  }
  EXPECT_GT(agree, 100000);  // both outcomes, many near the limit
  EXPECT_GT(disagree, 100000);
  for (const ViewPair& v : {ViewPair{1e-30f, 1e30f, 1e30f, 1e-30f}, ViewPair{1e30f, 1e-30f, 1e-30f, 1e30f},
                            ViewPair{0.5f, 0.5f, 0.5f, 0.5f}})
    for (const float variance : {0.0f, 1e-4f, 1.0f})
      EXPECT_EQ(views_disagree(v, variance, 5.0f), disagree_by_logarithm(v, variance, 5.0f));
}

TEST(RightView, LinearisesEncodedImagesAsTheLeftOnesAre) {
  cv::Mat encoded(2, 2, CV_8UC3, cv::Scalar(10, 128, 250));
  RightView view;
  view.configure(encoded, CameraResponse{});
  const LinearImage lin = linearise(encoded, CameraResponse{});
  const cv::Vec3f expected = lin.rgb.at<cv::Vec3f>(1, 1);
  const cv::Vec3f got = view.linear_at(encoded, 1, 1);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], expected[c], 1e-6f);
  cv::Mat wide(2, 2, CV_16UC3, cv::Scalar(1000, 30000, 65535));
  view.configure(wide, CameraResponse{});
  const cv::Vec3f w = view.linear_at(wide, 0, 0);
  EXPECT_NEAR(w[2], 1.0f, 1e-6f);
  EXPECT_NEAR(w[1], static_cast<float>(linearise_value(30000.0 / 65535.0, CameraResponse{})), 1e-6f);
  cv::Mat linear(2, 2, CV_32FC3, cv::Scalar(0.25, 0.5, 0.75));
  view.configure(linear, CameraResponse{});
  EXPECT_EQ(view.linear_at(linear, 0, 1), cv::Vec3f(0.25f, 0.5f, 0.75f));
}

TEST(RightView, RejectsOtherTypes) {
  RightView view;
  EXPECT_THROW(view.configure(cv::Mat(2, 2, CV_8UC1), CameraResponse{}), InputError);
  EXPECT_THROW(view.configure(cv::Mat(2, 2, CV_64FC3), CameraResponse{}), InputError);
}

}  // namespace
}  // namespace probeless::shadow
