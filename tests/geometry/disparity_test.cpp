#include "probeless/error.hpp"
#include "probeless/geometry.hpp"

#include <opencv2/imgproc.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace probeless {
namespace {

// A textured fronto-parallel plane at disparity d (sub-pixel): right(x) = left(x + d).
struct Pair {
  cv::Mat left, right;
};
Pair textured_pair(double d, int w = 320, int h = 240) {
  cv::Mat tex(h, w + 64, CV_32F);
  cv::RNG rng(7);
  rng.fill(tex, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(tex, tex, cv::Size(0, 0), 1.2);
  cv::normalize(tex, tex, 20, 235, cv::NORM_MINMAX);
  cv::Mat mapx(h, w, CV_32F), mapy(h, w, CV_32F);
  Pair p;
  for (int view = 0; view < 2; ++view) {
    const double shift = view == 0 ? 0.0 : d;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        mapx.at<float>(y, x) = static_cast<float>(x + shift);
        mapy.at<float>(y, x) = static_cast<float>(y);
      }
    cv::Mat g, g8, rgb;
    cv::remap(tex, g, mapx, mapy, cv::INTER_CUBIC, cv::BORDER_REFLECT);
    g.convertTo(g8, CV_8U);
    cv::cvtColor(g8, rgb, cv::COLOR_GRAY2RGB);
    (view == 0 ? p.left : p.right) = rgb;
  }
  return p;
}

// Median and density over the part of the image right of the search range.
std::pair<double, double> median_and_density(const cv::Mat& disp, int border) {
  std::vector<float> v;
  int total = 0;
  for (int y = 8; y < disp.rows - 8; ++y)
    for (int x = border; x < disp.cols - 8; ++x) {
      ++total;
      if (std::isfinite(disp.at<float>(y, x))) v.push_back(disp.at<float>(y, x));
    }
  if (v.empty()) return {NAN, 0.0};
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return {v[v.size() / 2], static_cast<double>(v.size()) / total};
}

TEST(Disparity, EveryMethodFindsAPlaneAtSubPixelDisparity) {
  const double d = 10.4;
  const Pair p = textured_pair(d);
  using M = DisparityConfig::Method;
  for (M m : {M::BM, M::SGBM, M::SGBM_HH, M::SGBM_3WAY})
    for (int downscale : {1, 2})
      for (bool wls : {false, true}) {
        DisparityConfig c;
        c.method = m;
        c.downscale = downscale;
        c.wls = wls;
        c.block_size = m == M::BM ? 9 : 5;
        const cv::Mat disp = compute_disparity(p.left, p.right, c);
        ASSERT_EQ(disp.size(), p.left.size());
        ASSERT_EQ(disp.type(), CV_32FC1);
        const auto [median, density] = median_and_density(disp, 40);
        const std::string what = "method " + std::to_string(static_cast<int>(m)) + " downscale " +
                                 std::to_string(downscale) + " wls " + std::to_string(wls);
        EXPECT_NEAR(median, d, 0.25 * downscale) << what;
        EXPECT_GT(density, 0.9) << what;
      }
}

TEST(Disparity, PresetsWork) {
  const Pair p = textured_pair(7.0);
  for (const auto& c : {DisparityConfig::fast(), DisparityConfig::balanced(), DisparityConfig::accurate()})
    EXPECT_NEAR(median_and_density(compute_disparity(p.left, p.right, c), 40).first, 7.0, 0.5);
}

TEST(Disparity, ZeroAndSearchLimitDisparityStayInRange) {
  const Pair same = textured_pair(0.0);
  DisparityConfig c;
  const cv::Mat zero = compute_disparity(same.left, same.right, c);
  const auto [median, density] = median_and_density(zero, 40);
  EXPECT_NEAR(median, 0.0, 0.25);
  EXPECT_GT(density, 0.5);
  // Zero disparity is infinitely far: no depth.
  CameraIntrinsics cam;
  cam.fx = cam.fy = 300;
  cam.baseline_m = 0.1;
  const cv::Mat depth = depth_from_disparity(zero, cam);
  EXPECT_LT(cv::countNonZero(depth == depth), 0.1 * depth.total());
  // Beyond the search range: values are NaN or inside [0, range), never garbage.
  const Pair far = textured_pair(40.0);
  c.num_disparities = 32;
  const cv::Mat lim = compute_disparity(far.left, far.right, c);
  double lo = 0, hi = 0;
  cv::Mat finite_mask = lim == lim;
  cv::minMaxLoc(lim, &lo, &hi, nullptr, nullptr, finite_mask);
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(hi, 32.0);
}

TEST(Disparity, LeftBorderIsMatchedWithinTheRightView) {
  // With a 96 px search range OpenCV alone leaves the leftmost 96 columns
  // empty; padding matches them, except where x < d (outside the right view).
  const double d = 10.0;
  const Pair p = textured_pair(d);
  for (const auto method : {DisparityConfig::Method::BM, DisparityConfig::Method::SGBM}) {
    DisparityConfig c;
    c.method = method;
    c.block_size = method == DisparityConfig::Method::BM ? 9 : 5;
    c.num_disparities = 96;
    const cv::Mat padded = compute_disparity(p.left, p.right, c);
    c.pad_left = false;
    const cv::Mat unpadded = compute_disparity(p.left, p.right, c);
    const cv::Mat strip = padded(cv::Rect(16, 8, 80, padded.rows - 16));
    EXPECT_GT(cv::countNonZero(strip == strip), 0.9 * strip.total());
    cv::Mat bad = (cv::abs(strip - d) > 0.5) & (strip == strip);
    EXPECT_LT(cv::countNonZero(bad), 0.01 * strip.total());
    const cv::Mat strip_unpadded = unpadded(cv::Rect(16, 8, 80, padded.rows - 16));
    EXPECT_EQ(cv::countNonZero(strip_unpadded == strip_unpadded), 0);
    // No match may point outside the right image.
    for (int y = 0; y < padded.rows; ++y)
      for (int x = 0; x < 12; ++x) {
        const float v = padded.at<float>(y, x);
        EXPECT_FALSE(v > static_cast<float>(x)) << x << "," << y;
      }
  }
}

TEST(Disparity, HalfResolutionKeepsASubPixelSlope) {
  // A slanted plane (disparity rising 1 px per 40 rows): the upsampled half-
  // resolution disparity follows the slope instead of 2 px steps.
  const int w = 320, h = 240;
  cv::Mat tex(h, w + 64, CV_32F);
  cv::RNG(11).fill(tex, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(tex, tex, cv::Size(0, 0), 1.2);
  cv::Mat mapx(h, w, CV_32F), mapy(h, w, CV_32F), g, left8, right8;
  auto disparity_at = [](int y) { return 8.0 + y / 40.0; };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      mapx.at<float>(y, x) = static_cast<float>(x + disparity_at(y));
      mapy.at<float>(y, x) = static_cast<float>(y);
    }
  tex(cv::Rect(0, 0, w, h)).convertTo(left8, CV_8U);
  cv::remap(tex, g, mapx, mapy, cv::INTER_CUBIC, cv::BORDER_REFLECT);
  g.convertTo(right8, CV_8U);
  DisparityConfig c;
  c.method = DisparityConfig::Method::BM;
  c.downscale = 2;
  c.block_size = 9;
  const cv::Mat disp = compute_disparity(left8, right8, c);
  double sum_abs = 0;
  int n = 0;
  for (int y = 20; y < h - 20; ++y)
    for (int x = 40; x < w - 20; ++x) {
      const float v = disp.at<float>(y, x);
      if (!std::isfinite(v)) continue;
      sum_abs += std::abs(v - disparity_at(y));
      ++n;
    }
  ASSERT_GT(n, 1000);
  EXPECT_LT(sum_abs / n, 0.25);
}

TEST(Disparity, GapFillingClosesSmallHolesButNotEdges) {
  // A blank vertical band (no texture: BM leaves it unmatched) inside a plane.
  cv::Mat left = textured_pair(6.0).left.clone(), right = textured_pair(6.0).right.clone();
  left(cv::Rect(150, 0, 14, left.rows)).setTo(cv::Scalar::all(128));
  right(cv::Rect(144, 0, 14, right.rows)).setTo(cv::Scalar::all(128));
  DisparityConfig c;
  c.method = DisparityConfig::Method::BM;  // BM leaves untextured blocks unmatched
  c.block_size = 9;
  c.fill_gaps_px = 0;
  const cv::Mat holes = compute_disparity(left, right, c);
  c.fill_gaps_px = 16;
  const cv::Mat filled = compute_disparity(left, right, c);
  const cv::Mat band_h = holes(cv::Rect(146, 20, 22, 200)), band_f = filled(cv::Rect(146, 20, 22, 200));
  ASSERT_LT(cv::countNonZero(band_h == band_h), 0.9 * band_h.total());  // the band has holes
  EXPECT_GT(cv::countNonZero(band_f == band_f), 0.99 * band_f.total());
  cv::Mat off = (cv::abs(band_f - 6.0) > 0.5) & (band_f == band_f);
  EXPECT_LT(cv::countNonZero(off), 0.02 * band_f.total());
  EXPECT_THROW(
      [&] {
        DisparityConfig bad;
        bad.fill_gaps_px = -1;
        compute_disparity(left, right, bad);
      }(),
      InputError);
}

TEST(Disparity, BlankImagesGiveNoDisparityNotACrash) {
  const cv::Mat blank(120, 160, CV_8UC3, cv::Scalar::all(128));
  DisparityConfig bm;
  bm.method = DisparityConfig::Method::BM;
  bm.downscale = 2;
  bm.block_size = 9;
  const cv::Mat disp = compute_disparity(blank, blank, bm);
  EXPECT_LT(cv::countNonZero(disp == disp), 0.05 * disp.total());
}

// Bit for bit (NaN included): the same size and the same bytes.
bool same_bits(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) return false;
  return true;
}

// compute_disparity keeps its scratch maps and matcher between calls: a call
// after others (other settings, sizes, grey input) gives the same map as the
// first, a returned map is the caller's own (later calls leave it as it
// was), and a grey input is read, not written.
TEST(Disparity, RepeatedCallsGiveTheSameMapsAndOwnBuffers) {
  const Pair a = textured_pair(6.3), b = textured_pair(3.7, 200, 150);
  cv::Mat grey_left, grey_right;
  cv::cvtColor(a.left, grey_left, cv::COLOR_RGB2GRAY);
  cv::cvtColor(a.right, grey_right, cv::COLOR_RGB2GRAY);
  const cv::Mat grey_left_before = grey_left.clone();
  for (const DisparityConfig& c : {DisparityConfig::fast(), DisparityConfig::balanced()}) {
    const cv::Mat first = compute_disparity(a.left, a.right, c);
    const cv::Mat first_copy = first.clone();
    DisparityConfig other = c;
    other.block_size = 7;
    const cv::Mat between = compute_disparity(b.left, b.right, other);
    const cv::Mat from_grey = compute_disparity(grey_left, grey_right, c);
    const cv::Mat again = compute_disparity(a.left, a.right, c);
    EXPECT_TRUE(same_bits(first, again));
    EXPECT_TRUE(same_bits(first, from_grey));
    EXPECT_TRUE(same_bits(first, first_copy));  // not written by the later calls
    EXPECT_NE(first.data, again.data);
    EXPECT_NE(between.data, again.data);
    EXPECT_GT(cv::countNonZero(first == first), first.total() / 2);  // a real map, not all NaN
  }
  EXPECT_TRUE(same_bits(grey_left, grey_left_before));
}

TEST(Disparity, BadInputIsAnInputError) {
  const Pair p = textured_pair(5.0);
  DisparityConfig c;
  EXPECT_THROW(compute_disparity(cv::Mat(), p.right, c), InputError);
  EXPECT_THROW(compute_disparity(p.left, p.right(cv::Rect(0, 0, 100, 100)), c), InputError);
  cv::Mat sixteen;
  p.left.convertTo(sixteen, CV_16U);
  EXPECT_THROW(compute_disparity(sixteen, sixteen, c), InputError);
  c.downscale = 0;
  EXPECT_THROW(compute_disparity(p.left, p.right, c), InputError);
}

}  // namespace
}  // namespace probeless
