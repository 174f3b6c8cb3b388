// The disparity search range follows the static scene, and widens again for
// anything nearer: unit rules on maps, and the pipeline on a stereo pair with
// a known disparity into which an object nearer than the old minimum moves.
#include "pipeline/search_range.hpp"

#include "probeless/pipeline.hpp"
#include "probeless/pipeline_config.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

using namespace probeless;

namespace {

cv::Mat map_of(float d, int w = 64, int h = 48) { return cv::Mat(h, w, CV_32F, cv::Scalar(d)); }

// The quantile over every 2nd row and column, by a sort of those values.
double sorted_quantile(const cv::Mat& map, double q) {
  std::vector<float> v;
  for (int y = 0; y < map.rows; y += 2)
    for (int x = 0; x < map.cols; x += 2)
      if (std::isfinite(map.at<float>(y, x))) v.push_back(map.at<float>(y, x));
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1))];
}

}  // namespace

TEST(FiniteQuantile, IsTheSortedValueAtEitherEndAndBetween) {
  // Whole pixels with many ties, and NaN/inf that do not count.
  cv::Mat map(240, 320, CV_32F);
  cv::RNG rng(7);
  rng.fill(map, cv::RNG::UNIFORM, 0, 200);
  for (int i = 0; i < 4000; ++i)
    map.at<float>(rng.uniform(0, map.rows), rng.uniform(0, map.cols)) = i % 2 ? NAN : INFINITY;
  cv::Mat ties;
  map.convertTo(ties, CV_32S);
  ties.convertTo(ties, CV_32F);
  for (const cv::Mat& m : {map, ties})
    for (const double q : {0.0, 1e-4, 0.01, 0.5, 0.9, 0.999, 1.0, 1.5})
      EXPECT_EQ(finite_quantile(m, q), sorted_quantile(m, q)) << "q = " << q;
  EXPECT_TRUE(std::isnan(finite_quantile(cv::Mat(4, 4, CV_32F, cv::Scalar(NAN)), 0.5)));
  EXPECT_TRUE(std::isnan(finite_quantile(cv::Mat(), 0.5)));
}

TEST(SearchRange, CoversTheNearestStaticSurfacePlusAMargin) {
  SearchRange r(96);
  EXPECT_EQ(r.range_px(), 96);
  r.update(map_of(20), 96, map_of(20));
  // 20 px * 1.25 + 16 = 41 -> the next multiple of 16.
  EXPECT_EQ(r.range_px(), 48);
}

TEST(SearchRange, WithoutAStaticSceneSearchesEverything) {
  SearchRange r(96);
  r.update(map_of(20), 96, map_of(NAN));
  EXPECT_EQ(r.range_px(), 96);
}

TEST(SearchRange, NeverExceedsTheConfiguredRange) {
  SearchRange r(64);
  r.update(map_of(60), 64, map_of(60));
  EXPECT_EQ(r.range_px(), 64);
}

TEST(SearchRange, MatchesPiledUpAtTheRangesEndWidenItAgain) {
  SearchRange r(96);
  r.update(map_of(20), 96, map_of(20));
  ASSERT_EQ(r.range_px(), 48);
  // Something nearer than 48 px: its pixels match at the end of the range.
  cv::Mat now = map_of(20);
  now(cv::Rect(10, 10, 8, 8)).setTo(47);
  r.update(now, 48, map_of(20));
  EXPECT_EQ(r.range_px(), 96);
}

TEST(SearchRange, StaticPixelsLosingTheirMatchWidenIt) {
  SearchRange r(96);
  for (int i = 0; i < 3; ++i) r.update(map_of(20), i == 0 ? 96 : 48, map_of(20));
  ASSERT_EQ(r.range_px(), 48);
  cv::Mat now = map_of(20);
  now(cv::Rect(0, 0, 16, 16)).setTo(NAN);  // 8 % of the frame
  r.update(now, 48, map_of(20));
  EXPECT_EQ(r.range_px(), 96);
}

TEST(SearchRange, ANearObjectSeenRecentlyKeepsTheRangeWide) {
  SearchRangeConfig c;
  c.hold_frames = 3;
  SearchRange r(128, c);
  r.update(map_of(20), 128, map_of(20));
  cv::Mat with_object = map_of(20);
  with_object(cv::Rect(0, 0, 32, 24)).setTo(60);  // a quarter of the frame at 60 px
  r.update(with_object, 128, map_of(20));
  EXPECT_EQ(r.range_px(), 96);  // 60 * 1.25 + 16 = 91 -> 96
  for (int i = 0; i < 3; ++i) {
    r.update(map_of(20), 96, map_of(20));
    EXPECT_EQ(r.range_px(), i < 2 ? 96 : 48) << "frame " << i << " after the object left";
  }
}

TEST(SearchRange, TheWholeRangeIsSearchedAgainPeriodically) {
  SearchRangeConfig c;
  c.recheck_frames = 4;
  SearchRange r(96, c);
  std::vector<int> ranges;
  int searched = 96;
  for (int i = 0; i < 9; ++i) {
    r.update(map_of(20), searched, map_of(20));
    searched = r.range_px();
    ranges.push_back(searched);
  }
  EXPECT_EQ(ranges, (std::vector<int>{48, 48, 48, 96, 48, 48, 48, 96, 48}));
}

TEST(SearchRange, ResetSearchesEverything) {
  SearchRange r(96);
  r.update(map_of(20), 96, map_of(20));
  r.reset(64);
  EXPECT_EQ(r.range_px(), 64);
}

namespace {

// A rectified pair of a textured plane at `background` px disparity, with a
// block at `block` px in front of it (none when block <= 0). In left-image
// coordinates the scene is a fixed random texture; the right image shows each
// left pixel x at x - d (the nearest surface wins), and background the left
// image does not see (behind the block) where nothing lands.
Frame stereo_frame(std::int64_t index, float background, float block) {
  const int w = 320, h = 240;
  static const cv::Mat texture = [] {
    cv::Mat t(h, w + 128, CV_8U);
    cv::RNG rng(7);
    rng.fill(t, cv::RNG::UNIFORM, 0, 256);
    cv::GaussianBlur(t, t, cv::Size(3, 3), 0);
    return t;
  }();
  const cv::Rect object(120, 80, 80, 80);
  cv::Mat left = texture(cv::Rect(0, 0, w, h)).clone();
  cv::Mat right(h, w, CV_8U), nearest(h, w, CV_32F, cv::Scalar(-1));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float d = block > 0 && object.contains(cv::Point(x, y)) ? block : background;
      const int xr = x - static_cast<int>(d);
      if (xr < 0 || d <= nearest.at<float>(y, xr)) continue;
      right.at<uchar>(y, xr) = left.at<uchar>(y, x);
      nearest.at<float>(y, xr) = d;
    }
  // Any texture the left image does not show (its transpose, read sideways).
  const cv::Mat hidden = texture(cv::Rect(128, 0, w, h)).t();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (nearest.at<float>(y, x) < 0) right.at<uchar>(y, x) = hidden.at<uchar>(x, y);
  Frame f;
  f.index = index;
  f.t = TimePoint{} + std::chrono::milliseconds(250 * index);
  cv::cvtColor(left, f.left, cv::COLOR_GRAY2RGB);
  cv::cvtColor(right, f.right, cv::COLOR_GRAY2RGB);
  return f;
}

Rig stereo_rig() {
  Rig rig;
  rig.camera.width = 320;
  rig.camera.height = 240;
  rig.camera.fx = rig.camera.fy = 300;
  rig.camera.cx = 159.5;
  rig.camera.cy = 119.5;
  rig.camera.baseline_m = 0.2;
  return rig;
}

double median_in(const cv::Mat& disparity, const cv::Rect& r) {
  std::vector<float> v;
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x)
      if (std::isfinite(disparity.at<float>(y, x))) v.push_back(disparity.at<float>(y, x));
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

TEST(PipelineSearchRange, AFixedRangeIsTheDefault) {
  PipelineConfig config = preset_config("balanced");
  config.disparity_source = "compute";
  Pipeline pipeline(stereo_rig(), config);
  for (int i = 0; i < 4; ++i) {
    pipeline.process(stereo_frame(i, 12, 0));
    EXPECT_EQ(pipeline.last_geometry().disparity_search_px, 96) << "frame " << i;
  }
}

TEST(PipelineSearchRange, NarrowsToTheSceneAndWidensForANearerObject) {
  PipelineConfig config = preset_config("balanced");
  config.disparity_source = "compute";
  config.adaptive_range = true;
  Pipeline pipeline(stereo_rig(), config);
  std::vector<int> searched;
  for (int i = 0; i < 5; ++i) {
    pipeline.process(stereo_frame(i, 12, 0));
    searched.push_back(pipeline.last_geometry().disparity_search_px);
  }
  // The first two frames search everything; then 12 px * 1.25 + 16 -> 32.
  EXPECT_EQ(searched, (std::vector<int>{96, 96, 32, 32, 32}));
  // An object at 70 px, far nearer than the 32 px now searched, walks in.
  const cv::Rect inner(130, 90, 60, 60);  // inside the block (left-image coordinates)
  bool found = false;
  for (int i = 5; i < 10 && !found; ++i) {
    pipeline.process(stereo_frame(i, 12, 70));
    const double d = median_in(pipeline.last_geometry().disparity, inner);
    found = std::abs(d - 70) < 1.0;
  }
  EXPECT_TRUE(found) << "the object nearer than the old minimum was never matched";
  EXPECT_EQ(pipeline.last_geometry().disparity_search_px, 96);
}
