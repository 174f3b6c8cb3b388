#include "geometry/wls_filter.hpp"

#include "probeless/error.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless {
namespace {

constexpr int kW = 64, kH = 40;

cv::Mat noise_guide(int seed) {
  cv::Mat g(kH, kW, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(g, cv::RNG::UNIFORM, 0, 256);
  return g;
}

// Guide 40 left of `edge`, 200 from it on; disparity 10 left, 20 right.
struct Step {
  cv::Mat guide, disparity;
};
Step step_scene(int edge) {
  Step s{cv::Mat(kH, kW, CV_8UC1, cv::Scalar(40)), cv::Mat(kH, kW, CV_32FC1, cv::Scalar(10.0f))};
  s.guide.colRange(edge, kW).setTo(200);
  s.disparity.colRange(edge, kW).setTo(20.0f);
  return s;
}

cv::Mat full_confidence() { return cv::Mat(kH, kW, CV_32FC1, cv::Scalar(255.0f)); }

TEST(WlsDensify, ConstantStaysConstantWhateverTheGuide) {
  const cv::Mat d(kH, kW, CV_32FC1, cv::Scalar(12.5f));
  cv::Mat conf(kH, kW, CV_32FC1);
  cv::RNG(3).fill(conf, cv::RNG::UNIFORM, 1.0, 255.0);
  const cv::Mat out = wls_densify(d, conf, noise_guide(1), WlsSmoothing{});
  double lo = 0, hi = 0;
  cv::minMaxLoc(out, &lo, &hi);
  EXPECT_NEAR(lo, 12.5, 1e-3);
  EXPECT_NEAR(hi, 12.5, 1e-3);
}

TEST(WlsDensify, AStepEdgeInTheGuideKeepsTheDisparityEdge) {
  const Step s = step_scene(kW / 2);
  const cv::Mat out = wls_densify(s.disparity, full_confidence(), s.guide, WlsSmoothing{});
  for (int y = 0; y < kH; ++y) {
    EXPECT_NEAR(out.at<float>(y, kW / 2 - 1), 10.0f, 0.05f) << y;
    EXPECT_NEAR(out.at<float>(y, kW / 2), 20.0f, 0.05f) << y;
  }
}

TEST(WlsDensify, WithoutAGuideEdgeTheDisparityEdgeIsSmoothed) {
  // The control for the test above: the same disparity under a flat guide blurs.
  Step s = step_scene(kW / 2);
  s.guide.setTo(100);
  const cv::Mat out = wls_densify(s.disparity, full_confidence(), s.guide, WlsSmoothing{});
  EXPECT_GT(out.at<float>(kH / 2, kW / 2 - 1), 11.0f);
  EXPECT_LT(out.at<float>(kH / 2, kW / 2), 19.0f);
}

TEST(WlsDensify, HolesFillFromConfidentNeighboursOnTheirSideOfAnEdge) {
  Step s = step_scene(kW / 2);
  cv::Mat conf = full_confidence();
  const cv::Rect hole(kW / 2 - 10, 10, 10, 20);  // left of the edge, touching it
  s.disparity(hole).setTo(NAN);
  conf(cv::Rect(kW / 2 - 14, 14, 4, 4)).setTo(0.0f);  // doubtful pixels too
  const cv::Mat out = wls_densify(s.disparity, conf, s.guide, WlsSmoothing{});
  for (int y = hole.y; y < hole.y + hole.height; ++y)
    for (int x = hole.x - 4; x < hole.x + hole.width; ++x) {
      ASSERT_TRUE(std::isfinite(out.at<float>(y, x))) << x << "," << y;
      EXPECT_NEAR(out.at<float>(y, x), 10.0f, 0.2f) << x << "," << y;
    }
}

TEST(WlsDensify, NoConfidenceAnywhereGivesNaN) {
  const cv::Mat d(kH, kW, CV_32FC1, cv::Scalar(NAN));
  const cv::Mat out = wls_densify(d, full_confidence(), noise_guide(2), WlsSmoothing{});
  EXPECT_EQ(cv::countNonZero(out == out), 0);  // NaN != NaN everywhere
}

TEST(WlsDensify, EmptyOrMismatchedInputIsAnError) {
  EXPECT_THROW(wls_densify(cv::Mat(), cv::Mat(), cv::Mat(), WlsSmoothing{}), InputError);
  const cv::Mat d(kH, kW, CV_32FC1, cv::Scalar(1.0f));
  EXPECT_THROW(wls_densify(d, cv::Mat(kH, kW + 1, CV_32FC1), noise_guide(1), WlsSmoothing{}), InputError);
  cv::Mat colour_guide(kH, kW, CV_8UC3, cv::Scalar::all(0));
  EXPECT_THROW(wls_densify(d, full_confidence(), colour_guide, WlsSmoothing{}), InputError);
}

TEST(FastGlobalSmooth, MatchesADirectSolveOfOneRow) {
  // One row, one sweep of lambda: (I + lambda L_w) u = f, L_w the weighted
  // path Laplacian, solved densely for comparison.
  const cv::Mat guide = noise_guide(5).row(0).clone();
  cv::Mat f(1, kW, CV_32FC1);
  cv::RNG(6).fill(f, cv::RNG::UNIFORM, -5.0, 5.0);
  // A single-row image: the column sweeps have one sample each and change nothing.
  WlsSmoothing s;
  s.lambda = 4.0;
  s.iterations = 1;
  const double lambda_1 = 1.5 * 1.0 / 3.0 * s.lambda;  // Min et al.'s first sweep of T = 1
  cv::Mat a = cv::Mat::eye(kW, kW, CV_64F);
  for (int x = 0; x + 1 < kW; ++x) {
    const double w =
        lambda_1 * std::exp(-std::abs(guide.at<uchar>(0, x + 1) - guide.at<uchar>(0, x)) / s.sigma_color);
    a.at<double>(x, x) += w;
    a.at<double>(x + 1, x + 1) += w;
    a.at<double>(x, x + 1) -= w;
    a.at<double>(x + 1, x) -= w;
  }
  cv::Mat f64, expected;
  f.convertTo(f64, CV_64F);
  cv::solve(a, f64.t(), expected);
  cv::Mat u = f.clone();
  fast_global_smooth(guide, u, s);
  for (int x = 0; x < kW; ++x) EXPECT_NEAR(u.at<float>(0, x), expected.at<double>(x), 1e-4) << x;
}

TEST(LeftRightConfidence, AgreementIsConfidentDisagreementAndNaNAreNot) {
  cv::Mat left(4, 30, CV_32FC1, cv::Scalar(5.0f)), right(4, 30, CV_32FC1, cv::Scalar(5.0f));
  right.at<float>(1, 10 - 5) = 5.75f;  // half the tolerance off
  right.at<float>(2, 10 - 5) = 9.0f;   // far off
  left.at<float>(3, 10) = NAN;
  const cv::Mat c = left_right_confidence(left, right, 1.5f);
  EXPECT_FLOAT_EQ(c.at<float>(0, 10), 255.0f);
  EXPECT_NEAR(c.at<float>(1, 10), 127.5f, 1e-3);
  EXPECT_FLOAT_EQ(c.at<float>(2, 10), 0.0f);
  EXPECT_FLOAT_EQ(c.at<float>(3, 10), 0.0f);
  EXPECT_FLOAT_EQ(c.at<float>(0, 2), 0.0f);  // x - d < 0: the match leaves the right view
}

TEST(SuppressDepthEdges, ConfidenceDropsOnlyWithinTheRadiusOfAJump) {
  const Step s = step_scene(kW / 2);  // disparity 10 | 20 between columns kW/2 - 1 and kW/2
  cv::Mat conf = full_confidence();
  suppress_depth_edges(conf, s.disparity, 2, 1.0f);
  for (int x = 0; x < kW; ++x) {
    const bool near = x >= kW / 2 - 3 && x <= kW / 2 + 2;
    EXPECT_FLOAT_EQ(conf.at<float>(kH / 2, x), near ? 0.0f : 255.0f) << x;
  }
  cv::Mat smooth_conf = full_confidence();
  cv::Mat ramp(kH, kW, CV_32FC1);
  for (int x = 0; x < kW; ++x) ramp.col(x).setTo(0.5f * static_cast<float>(x));  // slope below the threshold
  suppress_depth_edges(smooth_conf, ramp, 2, 1.0f);
  EXPECT_EQ(cv::countNonZero(smooth_conf != 255.0f), 0);
}

}  // namespace
}  // namespace probeless
