#include "synth/texture.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace probeless::synth;

TEST(Texture, ValueNoiseIsBoundedSmoothAndSeeded) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-50, 50);
  double max_abs = 0, max_step = 0;
  int differs = 0;
  for (int i = 0; i < 2000; ++i) {
    const cv::Vec3d p{u(rng), u(rng), u(rng)};
    const double v = value_noise(p, 1);
    max_abs = std::max(max_abs, std::abs(v));
    max_step = std::max(max_step, std::abs(value_noise(p + cv::Vec3d(1e-4, 0, 0), 1) - v));
    EXPECT_EQ(v, value_noise(p, 1));
    differs += v != value_noise(p, 2);
  }
  EXPECT_LE(max_abs, 1.0);
  EXPECT_GT(max_abs, 0.5);
  EXPECT_LT(max_step, 1e-3);
  EXPECT_GT(differs, 1900);
}

TEST(Texture, BandLimitFadesFineDetailWithFootprint) {
  double var_near = 0, var_far = 0;
  for (int i = 0; i < 500; ++i) {
    const cv::Vec3d p{i * 0.0371, i * 0.0193, 0};
    var_near += std::pow(band_limited_noise(p, 0.01, 4, 0.001, 5), 2);
    var_far += std::pow(band_limited_noise(p, 0.01, 4, 10.0, 5), 2);
  }
  EXPECT_GT(var_near, 5.0);
  EXPECT_EQ(var_far, 0.0);
}

TEST(Texture, AlbedosStayInRangeForAllMaterials) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0, 3);
  for (Material m : {Material::Asphalt, Material::Brick, Material::Wood, Material::Cloth, Material::Skin}) {
    double lo = 1, hi = 0;
    for (int i = 0; i < 3000; ++i) {
      SurfaceHit h;
      h.material = m;
      h.local = {u(rng), u(rng), u(rng)};
      const cv::Vec3d a = surface_albedo(h, 0.005, 11);
      for (int c = 0; c < 3; ++c) {
        lo = std::min(lo, a[c]);
        hi = std::max(hi, a[c]);
      }
    }
    EXPECT_GE(lo, 0.04) << static_cast<int>(m);
    EXPECT_LE(hi, 0.7) << static_cast<int>(m);
    EXPECT_GT(hi - lo, 0.03) << "textured " << static_cast<int>(m);
  }
}

TEST(Texture, BrickIsReddishAsphaltGrey) {
  SurfaceHit brick, asphalt;
  brick.material = Material::Brick;
  asphalt.material = Material::Asphalt;
  cv::Vec3d b_sum(0, 0, 0), a_sum(0, 0, 0);
  for (int i = 0; i < 400; ++i) {
    brick.local = asphalt.local = {i * 0.0137, 0.0, 0.5 + i * 0.0071};
    b_sum += surface_albedo(brick, 0.005, 1);
    a_sum += surface_albedo(asphalt, 0.005, 1);
  }
  EXPECT_GT(b_sum[0], 1.8 * b_sum[2]);
  EXPECT_NEAR(a_sum[0] / a_sum[2], 1.05, 0.05);
}
