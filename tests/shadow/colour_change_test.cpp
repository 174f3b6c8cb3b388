#include "shadow/colour_change.hpp"

#include "probeless/response.hpp"

#include <gtest/gtest.h>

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

TEST(ColourChangeRow, EqualsThePerPixelTestToTheBit) {
  NoiseEstimate noise;
  for (int i = 0; i < NoiseEstimate::kLutSize; ++i) noise.sigma_lut[i] = 0.002f + 0.01f * i / 255.0f;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> value(0.0f, 1.2f), change(0.9f, 1.1f);
  std::uniform_int_distribution<int> odd(0, 40);
  const cv::Vec3f gain(1.03f, 0.98f, 1.01f);
  const float k = 5.0f;
  for (const int cols : {1, 3, 4, 7, 16, 33, 640, 643}) {
    std::vector<cv::Vec3f> now(cols), ref(cols);
    std::vector<std::uint8_t> fn(cols, 0), fr(cols, 0), code(cols, 255);
    for (int x = 0; x < cols; ++x) {
      for (int c = 0; c < 3; ++c) {
        ref[x][c] = value(rng);
        now[x][c] = ref[x][c] * change(rng);  // mostly near the threshold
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
        default:
          break;
      }
    }
    colour_change_row(now.data(), ref.data(), fn.data(), fr.data(), cols, gain, k, noise, code.data());
    int changed = 0;
    for (int x = 0; x < cols; ++x) {
      EXPECT_EQ(code[x], expected_code(now[x], ref[x], fn[x] | fr[x], gain, k, noise)) << cols << " x " << x;
      changed += code[x] != kUnchanged;
    }
    if (cols >= 640) {
      EXPECT_GT(changed, cols / 4);  // both outcomes are exercised
    }
  }
}

}  // namespace
}  // namespace probeless::shadow
