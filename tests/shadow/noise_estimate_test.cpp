#include "shadow/noise_estimate.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace probeless::shadow {
namespace {

struct Pair {
  cv::Mat now, ref, flags, disp_now, disp_ref;
};

// Reference: random texture; now: ref * gain with relative noise; 10 % of the
// pixels shadowed (x0.35) and 5 % with a depth change.
Pair make_pair(cv::Vec3f gain, float rel_noise, float disp_noise, unsigned seed = 3) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.05f, 0.3f);
  std::normal_distribution<float> n(0.0f, 1.0f);
  const cv::Size size(200, 160);
  Pair p{cv::Mat(size, CV_32FC3), cv::Mat(size, CV_32FC3), cv::Mat::zeros(size, CV_8UC1),
         cv::Mat(size, CV_32F), cv::Mat(size, CV_32F)};
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const cv::Vec3f ref(u(rng), u(rng), u(rng));
      const float common = 1.0f + rel_noise * n(rng);
      cv::Vec3f now;
      const bool shadow = x < 20, moving = x >= 190;
      for (int c = 0; c < 3; ++c) now[c] = gain[c] * ref[c] * common * (shadow ? 0.35f : 1.0f);
      p.ref.at<cv::Vec3f>(y, x) = ref;
      p.now.at<cv::Vec3f>(y, x) = now;
      p.disp_ref.at<float>(y, x) = 10.0f + disp_noise * n(rng);
      p.disp_now.at<float>(y, x) = (moving ? 20.0f : 10.0f) + disp_noise * n(rng);
    }
  return p;
}

NoiseEstimate estimate(const Pair& p, NoiseConfig config = {}) {
  NoiseScratch scratch;
  return estimate_noise(p.now, p.flags, p.disp_now, p.ref, p.flags, p.disp_ref, config, scratch);
}

TEST(NoiseEstimate, RecoversPerChannelGainDespiteShadows) {
  const auto e = estimate(make_pair({1.1f, 0.95f, 0.9f}, 0.02f, 0.1f));
  EXPECT_NEAR(e.gain[0], 1.1f, 0.01f);
  EXPECT_NEAR(e.gain[1], 0.95f, 0.01f);
  EXPECT_NEAR(e.gain[2], 0.9f, 0.01f);
}

TEST(NoiseEstimate, DisparityThresholdFollowsItsNoise) {
  const auto quiet = estimate(make_pair({1, 1, 1}, 0.02f, 0.0f));
  EXPECT_FLOAT_EQ(quiet.disparity_threshold_px, 0.05f);  // the configured floor
  const auto noisy = estimate(make_pair({1, 1, 1}, 0.02f, 0.2f));
  // Difference of two N(0, 0.2) is N(0, 0.283); k sigma of it.
  const float k = static_cast<float>(NoiseConfig{}.disparity_k_sigma);
  EXPECT_NEAR(noisy.disparity_threshold_px, k * 0.2f * std::sqrt(2.0f), 0.03f * k);
}

TEST(NoiseEstimate, HalfNormalQuantile) {
  EXPECT_NEAR(half_normal_quantile(0.5), 0.6745, 1e-3);
  EXPECT_NEAR(half_normal_quantile(0.9), 1.6449, 1e-3);
}

// Quantised, heavy-tailed stereo differences: 85 % of |dd| one 1/16 px quantum,
// 15 % at 0.5 px. The MAD sees only the quantum; the 0.9 quantile sees the tail.
TEST(NoiseEstimate, DisparityQuantileSeesTheHeavyTail) {
  Pair p = make_pair({1, 1, 1}, 0.02f, 0.0f);
  for (int y = 0; y < p.disp_now.rows; ++y)
    for (int x = 0; x < 190; ++x)
      p.disp_now.at<float>(y, x) = 10.0f + ((x + 3 * y) % 20 < 3 ? 0.5f : 0.0625f);
  NoiseConfig mad;
  NoiseConfig tail;
  tail.disparity_noise_quantile = 0.9;
  const float k = static_cast<float>(mad.disparity_k_sigma);
  EXPECT_NEAR(estimate(p, mad).disparity_threshold_px, k * 0.0625f / 0.6745f, 0.01f);
  EXPECT_NEAR(estimate(p, tail).disparity_threshold_px, k * 0.5f / 1.6449f, 0.01f);
  // On Gaussian noise both estimate the same sigma.
  const Pair g = make_pair({1, 1, 1}, 0.02f, 0.2f);
  EXPECT_NEAR(estimate(g, tail).disparity_threshold_px, estimate(g, mad).disparity_threshold_px, 0.05f * k);
}

TEST(NoiseEstimate, IntensityNoiseMatchesTheData) {
  const auto e = estimate(make_pair({1, 1, 1}, 0.03f, 0.1f));
  // Common relative noise 3 %: sigma of R+G+B is 0.03 * I.
  EXPECT_NEAR(e.intensity_noise_rel, 0.03f, 0.006f);
  const float mid = 0.5f;  // ~ the typical I = R+G+B of the texture
  EXPECT_NEAR(e.sigma(mid) / mid, 0.03f, 0.01f);
  // Common-mode noise leaves chromaticity untouched.
  EXPECT_LT(e.chroma_sigma, 0.002f);
}

TEST(NoiseEstimate, NoUsablePixelsGivesUnitGain) {
  Pair p = make_pair({1.2f, 1.2f, 1.2f}, 0.0f, 0.0f);
  p.flags.setTo(1);  // kPixelSaturated
  const auto e = estimate(p);
  EXPECT_EQ(e.gain_samples, 0);
  EXPECT_EQ(e.gain, cv::Vec3f(1, 1, 1));
  EXPECT_TRUE(std::isfinite(e.sigma(1.0f)));
}

}  // namespace
}  // namespace probeless::shadow
