#include "shadow/colour_change.hpp"

#include "probeless/response.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace probeless::shadow {
namespace {

// The test as the detector states it, one pixel at a time.
std::uint8_t expected_code(const cv::Vec3f& now, const cv::Vec3f& ref, std::uint8_t flags, const cv::Vec3f& g,
                           float k, const NoiseEstimate& noise) {
  if (flags & kPixelNonFinite) return kUnchanged;
  const cv::Vec3f lit(g[0] * ref[0], g[1] * ref[1], g[2] * ref[2]);
  const float delta = (now[0] + now[1] + now[2]) - (lit[0] + lit[1] + lit[2]);
  if (!std::isfinite(delta)) return kUnchanged;
  const float threshold = k * noise.sigma(lit[0] + lit[1] + lit[2]);
  return delta > threshold ? kBrighter : delta < -threshold ? kDarker : kUnchanged;
}

// Noise tables of three shapes: rising (sensor noise), a bump (a table
// interpolated between sparse bins) and a saw (neighbouring entries apart).
std::vector<NoiseEstimate> noise_tables() {
  std::vector<NoiseEstimate> tables(3);
  for (int i = 0; i < NoiseEstimate::kLutSize; ++i) {
    const float u = static_cast<float>(i) / (NoiseEstimate::kLutSize - 1);
    tables[0].sigma_lut[i] = 0.002f + 0.01f * u;
    tables[1].sigma_lut[i] = 0.003f + 0.02f * std::exp(-40.0f * (u - 0.5f) * (u - 0.5f));
    tables[2].sigma_lut[i] = (i % 2 == 0 ? 0.004f : 0.001f) + 0.008f * u;
  }
  return tables;
}

TEST(UnchangedBound, LiesBelowTheThresholdAtEveryIntensity) {
  const float k = 5.0f;
  for (const NoiseEstimate& noise : noise_tables()) {
    const UnchangedBound bound = unchanged_bound(noise, k);
    ASSERT_GE(bound.cap, 0.0f);
    // Every entry's range and its edges, where the index's rounding decides,
    // plus intensities below zero and beyond the table.
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> intensity(-0.1f, 3.5f);
    std::vector<float> samples{-1.0f, 0.0f, 1e-9f, 3.0f, 10.0f, 1e6f};
    for (int i = 0; i < 200000; ++i) samples.push_back(intensity(rng));
    for (int i = 0; i < NoiseEstimate::kLutSize; ++i) {
      const float u = (i + 0.5f) / (NoiseEstimate::kLutSize - 1);
      const float edge = 3.0f * u * u;
      for (float e = std::nextafter(edge, 0.0f), n = 0; n < 8; ++n, e = std::nextafter(e, 10.0f))
        samples.push_back(e);
    }
    for (const float i_lit : samples)
      ASSERT_LE(std::min(bound.a + bound.b * i_lit, bound.cap), k * noise.sigma(i_lit)) << i_lit;
  }
}

TEST(UnchangedBound, CoversMostOfARisingThreshold) {
  // With sigma rising from 0.002 to 0.012 the line must reach most of the
  // threshold at mid and high intensities, else the bound saves nothing.
  const NoiseEstimate noise = noise_tables()[0];
  const UnchangedBound bound = unchanged_bound(noise, 5.0f);
  for (const float i_lit : {0.75f, 1.5f, 2.5f})
    EXPECT_GT(std::min(bound.a + bound.b * i_lit, bound.cap), 0.5f * 5.0f * noise.sigma(i_lit)) << i_lit;
}

TEST(UnchangedBound, NoneWhenAThresholdIsNotFinite) {
  NoiseEstimate noise = noise_tables()[0];
  noise.sigma_lut[17] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_LT(unchanged_bound(noise, 5.0f).cap, 0.0f);
  noise.sigma_lut[17] = std::numeric_limits<float>::infinity();
  EXPECT_LT(unchanged_bound(noise, 5.0f).cap, 0.0f);
}

// Rows of every length class (the vector part, the tail, both), pixels
// mostly near the threshold and a few odd ones: each code equals the test
// one pixel at a time.
// spread: the relative change of the ordinary pixels (0.1: mostly near the
// threshold; 0.001: mostly within the bound, a few changed among them).
void expect_rows_equal_the_per_pixel_test(const NoiseEstimate& noise, bool with_bound, float spread) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> value(0.0f, 1.2f), change(1.0f - spread, 1.0f + spread);
  std::uniform_int_distribution<int> odd(0, 40);
  const cv::Vec3f gain(1.03f, 0.98f, 1.01f);
  const float k = 5.0f;
  const UnchangedBound bound = with_bound ? unchanged_bound(noise, k) : UnchangedBound{};
  for (const int cols : {1, 3, 4, 7, 16, 33, 640, 643}) {
    std::vector<cv::Vec3f> now(cols), ref(cols);
    std::vector<std::uint8_t> fn(cols, 0), fr(cols, 0), code(cols, 255);
    for (int x = 0; x < cols; ++x) {
      for (int c = 0; c < 3; ++c) {
        ref[x][c] = value(rng);
        now[x][c] = gain[c] * ref[x][c] * change(rng);
      }
      switch (odd(rng)) {  // the odd pixels: NaN, infinity, negative, flagged
        case 0:
          now[x][1] = std::numeric_limits<float>::quiet_NaN();
          break;
        case 1:
          ref[x][2] = std::numeric_limits<float>::infinity();
          break;
        case 2:
          ref[x] = cv::Vec3f(-0.2f, 0.0f, 0.1f);
          break;
        case 3:
          fn[x] = kPixelNonFinite;
          break;
        case 4:
          fr[x] = kPixelSaturated;
          break;
        case 5:
          now[x] *= 0.7f;  // a shadow among quiet pixels
          break;
        default:
          break;
      }
    }
    colour_change_row(now.data(), ref.data(), fn.data(), fr.data(), cols, gain, k, noise, bound, code.data());
    int changed = 0, within = 0;
    for (int x = 0; x < cols; ++x) {
      EXPECT_EQ(code[x], expected_code(now[x], ref[x], fn[x] | fr[x], gain, k, noise)) << cols << " x " << x;
      changed += code[x] != kUnchanged;
      const float i_lit = gain[0] * ref[x][0] + gain[1] * ref[x][1] + gain[2] * ref[x][2];
      const float d = (now[x][0] + now[x][1] + now[x][2]) - i_lit;
      within += std::abs(d) <= std::min(bound.a + bound.b * i_lit, bound.cap);
    }
    if (cols >= 640 && spread > 0.01f) {
      EXPECT_GT(changed, cols / 4);  // both outcomes are exercised
    }
    if (cols >= 640 && spread < 0.01f && with_bound) {
      EXPECT_GT(within, cols * 3 / 4);  // the bound's path is taken
      EXPECT_GT(changed, 0);
    }
  }
}

TEST(ColourChangeRow, EqualsThePerPixelTestToTheBit) {
  for (const NoiseEstimate& noise : noise_tables())
    for (const bool with_bound : {false, true}) {
      SCOPED_TRACE(with_bound ? "with the bound" : "without a bound");
      for (const float spread : {0.1f, 0.001f})
        expect_rows_equal_the_per_pixel_test(noise, with_bound, spread);
    }
}

}  // namespace
}  // namespace probeless::shadow
