#include "shadow/depth_change.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <limits>
#include <random>

namespace probeless::shadow {
namespace {

// The definition the flood must meet: label the 8-connected regions of weak
// pixels, keep those holding a seed.
cv::Mat regions_with_seeds(const cv::Mat& weak, const std::vector<int>& seeds) {
  cv::Mat labels;
  const int n = cv::connectedComponents(weak, labels, 8, CV_32S);
  std::vector<bool> seeded(static_cast<std::size_t>(n), false);
  for (const int i : seeds)
    seeded[static_cast<std::size_t>(labels.at<int>(i / weak.cols, i % weak.cols))] = true;
  cv::Mat out = cv::Mat::zeros(weak.size(), CV_8UC1);
  for (int y = 0; y < weak.rows; ++y)
    for (int x = 0; x < weak.cols; ++x) {
      const int l = labels.at<int>(y, x);
      if (l > 0 && seeded[static_cast<std::size_t>(l)]) out.at<std::uint8_t>(y, x) = 255;
    }
  return out;
}

TEST(GrowFromSeeds, KeepsOnlyTheRegionsHoldingASeed) {
  // Three weak regions: a seeded body with a foot joined by a diagonal step,
  // and a patch apart from it with no seed.
  cv::Mat weak = cv::Mat::zeros(12, 12, CV_8UC1);
  weak(cv::Rect(1, 1, 3, 5)).setTo(255);  // body
  weak.at<std::uint8_t>(6, 4) = 255;      // diagonal to the body's corner (3, 5)
  weak(cv::Rect(5, 7, 2, 2)).setTo(255);  // foot, diagonal to (4, 6)
  weak(cv::Rect(9, 1, 2, 2)).setTo(255);  // unconnected patch
  std::vector<int> seeds{2 * 12 + 2};
  cv::Mat object = cv::Mat::zeros(weak.size(), CV_8UC1);
  grow_from_seeds(weak, seeds, object);
  EXPECT_EQ(cv::countNonZero(object), 15 + 1 + 4);
  EXPECT_EQ(object.at<std::uint8_t>(8, 6), 255);  // the foot's far corner
  EXPECT_EQ(object.at<std::uint8_t>(1, 9), 0);    // the patch
  EXPECT_TRUE(seeds.empty());
}

TEST(GrowFromSeeds, EqualsLabellingOnRandomMasks) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    cv::Mat weak(37, 53, CV_8UC1);
    std::bernoulli_distribution on(0.3 + 0.02 * trial);  // below and above percolation
    for (auto it = weak.begin<std::uint8_t>(); it != weak.end<std::uint8_t>(); ++it) *it = on(rng) ? 255 : 0;
    std::vector<int> seeds;
    std::uniform_int_distribution<int> pick(0, weak.rows * weak.cols - 1);
    for (int k = 0; k < 6; ++k)
      if (const int i = pick(rng); weak.data[i]) seeds.push_back(i);
    const cv::Mat expected = regions_with_seeds(weak, seeds);
    cv::Mat object = cv::Mat::zeros(weak.size(), CV_8UC1);
    grow_from_seeds(weak, seeds, object);
    EXPECT_EQ(cv::countNonZero(object != expected), 0) << "trial " << trial;
  }
}

// The marked list names every pixel the flood set, each once, and nothing
// else: zeroing those pixels leaves the map as zeroed as it was before.
TEST(GrowFromSeeds, ListsEveryMarkedPixelOnce) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    cv::Mat weak(29, 41, CV_8UC1);
    std::bernoulli_distribution on(0.35 + 0.03 * trial);
    for (auto it = weak.begin<std::uint8_t>(); it != weak.end<std::uint8_t>(); ++it) *it = on(rng) ? 255 : 0;
    std::vector<int> seeds;
    std::uniform_int_distribution<int> pick(0, weak.rows * weak.cols - 1);
    for (int k = 0; k < 5; ++k)
      if (const int i = pick(rng); weak.data[i] && std::find(seeds.begin(), seeds.end(), i) == seeds.end())
        seeds.push_back(i);
    cv::Mat object = cv::Mat::zeros(weak.size(), CV_8UC1);
    std::vector<int> marked{-1};  // appended to, not replaced
    grow_from_seeds(weak, seeds, object, &marked);
    ASSERT_EQ(marked.front(), -1);
    marked.erase(marked.begin());
    EXPECT_EQ(marked.size(), static_cast<std::size_t>(cv::countNonZero(object))) << "trial " << trial;
    std::sort(marked.begin(), marked.end());
    EXPECT_TRUE(std::adjacent_find(marked.begin(), marked.end()) == marked.end()) << "trial " << trial;
    for (const int i : marked) object.data[i] = 0;
    EXPECT_EQ(cv::countNonZero(object), 0) << "trial " << trial;
  }
}

// The detector's row test, then the flood over its marks.
TEST(MarkDepthChangeRow, StrongChangesSeedTheirWeakRegionOnly) {
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  cv::Mat before(20, 30, CV_32F, cv::Scalar(10.0f));
  cv::Mat now = before.clone();
  now(cv::Rect(2, 2, 6, 10)).setTo(13.0f);  // a body: strong change
  now(cv::Rect(4, 12, 3, 4)).setTo(10.3f);  // its feet below it: weak, touching
  now(cv::Rect(20, 5, 4, 4)).setTo(10.3f);  // a shadow edge's shift: weak, apart
  now.at<float>(15, 25) = kNaN;             // a lost match: weak, apart
  before.at<float>(0, 0) = kNaN;            // one regained: weak, apart
  const DepthChangeThresholds t{0.2f, 1.5f, true};
  cv::Mat weak(now.size(), CV_8UC1);
  std::vector<int> seeds;
  for (int y = 0; y < now.rows; ++y)
    mark_depth_change_row(now.ptr<float>(y), before.ptr<float>(y), now.cols, t, weak.ptr<std::uint8_t>(y),
                          y * now.cols, seeds);
  EXPECT_EQ(cv::countNonZero(weak), 60 + 12 + 16 + 2);
  EXPECT_EQ(seeds.size(), 60u);
  cv::Mat object = cv::Mat::zeros(weak.size(), CV_8UC1);
  grow_from_seeds(weak, seeds, object);
  EXPECT_EQ(cv::countNonZero(object), 60 + 12);
  EXPECT_EQ(object.at<std::uint8_t>(15, 5), 255);
  EXPECT_EQ(object.at<std::uint8_t>(6, 21), 0);
  EXPECT_EQ(object.at<std::uint8_t>(15, 25), 0);
}

// Sixteen pixels at a time (the tail one by one), the row test must give
// what it states per pixel.
TEST(MarkDepthChangeRow, EqualsThePerPixelTest) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> disparity(5.0f, 40.0f), step(-2.0f, 2.0f);
  std::uniform_int_distribution<int> odd(0, 20);
  const DepthChangeThresholds t{0.3f, 1.5f, true};
  for (const int cols : {1, 4, 6, 16, 17, 35, 641}) {
    std::vector<float> now(cols), before(cols);
    for (int x = 0; x < cols; ++x) {
      before[x] = disparity(rng);
      now[x] = before[x] + step(rng);
      switch (odd(rng)) {
        case 0:
          now[x] = std::numeric_limits<float>::quiet_NaN();
          break;
        case 1:
          before[x] = std::numeric_limits<float>::quiet_NaN();
          break;
        case 2:
          now[x] = before[x] = std::numeric_limits<float>::quiet_NaN();
          break;
        case 3:
          now[x] = std::numeric_limits<float>::infinity();
          break;
        default:
          break;
      }
    }
    std::vector<std::uint8_t> w(cols, 7);
    std::vector<int> seeds;
    mark_depth_change_row(now.data(), before.data(), cols, t, w.data(), 1000, seeds);
    std::vector<int> expected_seeds;
    for (int x = 0; x < cols; ++x) {
      const bool fin_n = std::isfinite(now[x]), fin_b = std::isfinite(before[x]);
      const float d = fin_n && fin_b ? std::abs(now[x] - before[x]) : 0.0f;
      EXPECT_EQ(w[x], fin_n != fin_b || d > t.weak ? 255 : 0) << cols << " x " << x;
      if (d > t.strong) expected_seeds.push_back(1000 + x);
    }
    EXPECT_EQ(seeds, expected_seeds);
  }
}

}  // namespace
}  // namespace probeless::shadow
