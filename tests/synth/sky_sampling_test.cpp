#include "synth/sky_sampling.hpp"

#include <gtest/gtest.h>

using namespace probeless::synth;

TEST(SkySampling, PatternsAreCosineDistributedUnitVectors) {
  const HemispherePatterns p(250, 8, 3);
  EXPECT_EQ(p.samples(), 256) << "rounded up to a square";
  double mean_z = 0, mean_x = 0;
  int above_60 = 0;
  for (int x = 0; x < 8; ++x) {
    const cv::Vec3d* d = p.pattern_for(x, 0, 0);
    for (int k = 0; k < p.samples(); ++k) {
      EXPECT_NEAR(cv::norm(d[k]), 1.0, 1e-12);
      EXPECT_GE(d[k][2], 0.0);
      mean_z += d[k][2];
      mean_x += d[k][0];
      above_60 += d[k][2] > std::cos(60.0 * CV_PI / 180.0);
    }
  }
  const double n = 8.0 * p.samples();
  // Cosine-weighted: E[cos theta] = 2/3, P(theta < 60 deg) = sin^2(60) = 0.75.
  EXPECT_NEAR(mean_z / n, 2.0 / 3.0, 2e-3);
  EXPECT_NEAR(mean_x / n, 0.0, 5e-3);
  EXPECT_NEAR(above_60 / n, 0.75, 5e-3);
}

TEST(SkySampling, PatternPerPixelIsFixedAndVaries) {
  const HemispherePatterns p(16, 32, 1);
  EXPECT_EQ(p.pattern_for(5, 7, 0), p.pattern_for(5, 7, 0));
  int distinct = 0;
  for (int x = 0; x < 20; ++x) distinct += p.pattern_for(x, 7, 0) != p.pattern_for(x + 1, 7, 0);
  EXPECT_GT(distinct, 15);
}

TEST(SkySampling, TangentFrameIsOrthonormal) {
  for (const cv::Vec3d& n : {cv::Vec3d(0, 0, 1), cv::Vec3d(0, 0, -1), cv::Vec3d(1, 0, 0),
                             cv::Vec3d(0.6, 0, 0.8), cv::Vec3d(0, -0.6, -0.8)}) {
    cv::Vec3d t, b;
    tangent_frame(n, t, b);
    EXPECT_NEAR(cv::norm(t), 1.0, 1e-12);
    EXPECT_NEAR(cv::norm(b), 1.0, 1e-12);
    EXPECT_NEAR(t.dot(b), 0.0, 1e-12);
    EXPECT_NEAR(t.dot(n), 0.0, 1e-12);
    EXPECT_NEAR(b.dot(n), 0.0, 1e-12);
  }
}
