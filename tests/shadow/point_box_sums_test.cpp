#include "shadow/point_box_sums.hpp"

#include "probeless/error.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace probeless::shadow {
namespace {

// The definition: every point within the box, summed directly.
cv::Vec4d brute_force(const std::vector<BoxPoint>& points, std::size_t i, int radius) {
  cv::Vec4d s = cv::Vec4d::all(0);
  for (const BoxPoint& p : points)
    if (std::abs(p.x - points[i].x) <= radius && std::abs(p.y - points[i].y) <= radius) s += p.value;
  return s;
}

TEST(PointBoxSums, KnownSumsOfAFewPoints) {
  // (2, 1) and (4, 1) are two columns apart; (3, 4) three rows below them.
  const std::vector<BoxPoint> points{{2, 1, {1, 0, 0, 1}}, {4, 1, {10, 0, 0, 1}}, {3, 4, {100, 0, 0, 1}}};
  BoxSumScratch scratch;
  std::vector<cv::Vec4d> sums;
  point_box_sums(points, 8, 1, sums, scratch);
  ASSERT_EQ(sums.size(), 3u);
  EXPECT_EQ(sums[0], cv::Vec4d(1, 0, 0, 1));  // radius 1: alone
  EXPECT_EQ(sums[1], cv::Vec4d(10, 0, 0, 1));
  EXPECT_EQ(sums[2], cv::Vec4d(100, 0, 0, 1));
  point_box_sums(points, 8, 2, sums, scratch);
  EXPECT_EQ(sums[0], cv::Vec4d(11, 0, 0, 2));  // radius 2: the two of row 1 see each other
  EXPECT_EQ(sums[1], cv::Vec4d(11, 0, 0, 2));
  EXPECT_EQ(sums[2], cv::Vec4d(100, 0, 0, 1));  // three rows down: still alone
  point_box_sums(points, 8, 3, sums, scratch);
  EXPECT_EQ(sums[0], cv::Vec4d(111, 0, 0, 3));
  EXPECT_EQ(sums[2], cv::Vec4d(111, 0, 0, 3));
}

TEST(PointBoxSums, RadiusZeroIsThePointItself) {
  const std::vector<BoxPoint> points{{0, 0, {1, 2, 3, 1}}, {1, 0, {4, 5, 6, 1}}, {0, 1, {7, 8, 9, 1}}};
  BoxSumScratch scratch;
  std::vector<cv::Vec4d> sums;
  point_box_sums(points, 2, 0, sums, scratch);
  for (std::size_t i = 0; i < points.size(); ++i) EXPECT_EQ(sums[i], points[i].value);
}

TEST(PointBoxSums, BoxesClippedAtTheImageEdges) {
  // A full 3x3 image of ones: a corner's 3x3 box holds 4 points, an edge's 6,
  // the centre's 9.
  std::vector<BoxPoint> points;
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 3; ++x) points.push_back({x, y, {1, 0, 0, 1}});
  BoxSumScratch scratch;
  std::vector<cv::Vec4d> sums;
  point_box_sums(points, 3, 1, sums, scratch);
  EXPECT_EQ(sums[0][3], 4);
  EXPECT_EQ(sums[1][3], 6);
  EXPECT_EQ(sums[4][3], 9);
  EXPECT_EQ(sums[8][3], 4);
}

TEST(PointBoxSums, MatchesTheDirectSumOnScatteredPoints) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> coord(0, 99);
  std::uniform_real_distribution<float> value(-1, 1);
  std::vector<cv::Point> pixels;
  for (int i = 0; i < 3000; ++i) pixels.emplace_back(coord(rng), coord(rng) / 2);
  std::sort(pixels.begin(), pixels.end(),
            [](cv::Point a, cv::Point b) { return a.y != b.y ? a.y < b.y : a.x < b.x; });
  pixels.erase(std::unique(pixels.begin(), pixels.end()), pixels.end());
  std::vector<BoxPoint> points;
  for (const cv::Point& p : pixels)
    points.push_back({p.x, p.y, cv::Vec4d(value(rng), value(rng), value(rng), 1)});
  BoxSumScratch scratch;
  std::vector<cv::Vec4d> sums;
  for (const int radius : {0, 1, 3, 6, 40}) {
    point_box_sums(points, 100, radius, sums, scratch);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const cv::Vec4d want = brute_force(points, i, radius);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(sums[i][c], want[c], 1e-9) << "radius " << radius;
      EXPECT_EQ(sums[i][3], want[3]) << "radius " << radius;  // counts are exact
    }
  }
}

TEST(PointBoxSums, AColumnThatEmptiedCarriesNoRounding) {
  // 1e17 then 1 in the same column: 1e17 - 1e17 + 1 is 1, but 1e17 + 1 - 1e17
  // would be 0 in double. The large one leaves before the small ones join.
  const std::vector<BoxPoint> points{{0, 0, {1e17, 0, 0, 1}}, {0, 25, {1, 0, 0, 1}}, {0, 30, {0.5, 0, 0, 1}}};
  BoxSumScratch scratch;
  std::vector<cv::Vec4d> sums;
  point_box_sums(points, 1, 10, sums, scratch);
  EXPECT_EQ(sums[0], cv::Vec4d(1e17, 0, 0, 1));
  EXPECT_EQ(sums[1], cv::Vec4d(1.5, 0, 0, 2));
  EXPECT_EQ(sums[2], cv::Vec4d(1.5, 0, 0, 2));
}

TEST(PointBoxSums, OnlyTheWantedSumsAreFormedWithEveryPointCounted) {
  const std::vector<BoxPoint> points{{0, 0, {1, 0, 0, 1}}, {1, 0, {2, 0, 0, 1}}, {0, 1, {4, 0, 0, 1}}};
  const std::vector<std::uint8_t> wanted{0, 1, 0};
  BoxSumScratch scratch;
  std::vector<cv::Vec4d> sums;
  point_box_sums(points, 2, 1, sums, scratch, &wanted);
  EXPECT_EQ(sums[0], cv::Vec4d::all(0));
  EXPECT_EQ(sums[1], cv::Vec4d(7, 0, 0, 3));  // the unwanted points count in its box
  EXPECT_EQ(sums[2], cv::Vec4d::all(0));
  const std::vector<std::uint8_t> too_few{1};
  EXPECT_THROW(point_box_sums(points, 2, 1, sums, scratch, &too_few), InputError);
}

TEST(PointBoxSums, NoPointsNoSums) {
  BoxSumScratch scratch;
  std::vector<cv::Vec4d> sums{cv::Vec4d::all(1)};
  point_box_sums({}, 640, 3, sums, scratch);
  EXPECT_TRUE(sums.empty());
}

TEST(PointBoxSums, RefusesPointsOutOfOrderOrOutsideTheImage) {
  BoxSumScratch scratch;
  std::vector<cv::Vec4d> sums;
  EXPECT_THROW(point_box_sums({{0, 2, {}}, {0, 1, {}}}, 4, 1, sums, scratch), InputError);
  EXPECT_THROW(point_box_sums({{4, 0, {}}}, 4, 1, sums, scratch), InputError);
  EXPECT_THROW(point_box_sums({{-1, 0, {}}}, 4, 1, sums, scratch), InputError);
  EXPECT_THROW(point_box_sums({{0, 0, {}}}, 4, -1, sums, scratch), InputError);
}

}  // namespace
}  // namespace probeless::shadow
