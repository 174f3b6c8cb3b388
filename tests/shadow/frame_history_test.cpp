#include "shadow/frame_history.hpp"

#include <gtest/gtest.h>

namespace probeless::shadow {
namespace {

TimePoint at_ms(int ms) { return TimePoint{} + std::chrono::milliseconds(ms); }

void store(FrameHistory& h, int ms, std::int64_t index, float value = 0) {
  h.store(at_ms(ms), index, cv::Mat(4, 4, CV_32FC3, cv::Scalar::all(value)), cv::Mat::zeros(4, 4, CV_8UC1),
          cv::Mat(4, 4, CV_32F, cv::Scalar(1.0f)));
}

TEST(FrameHistory, NearestWithinTolerance) {
  FrameHistory h(0.6, 16, 0.0);
  for (int i = 0; i < 5; ++i) store(h, 100 * i, i);
  const StoredFrame* f = h.nearest(at_ms(260), 0.05);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->index, 3);
  EXPECT_EQ(h.nearest(at_ms(1000), 0.1), nullptr);
  EXPECT_EQ(h.nearest(at_ms(250), 0.049), nullptr);
}

TEST(FrameHistory, SharesTheImagesItIsGiven) {
  FrameHistory h(1.0, 4, 0.0);
  cv::Mat rgb(2, 2, CV_32FC3, cv::Scalar::all(0.25));
  const cv::Mat flags = cv::Mat::zeros(2, 2, CV_8UC1), disparity(2, 2, CV_32F, cv::Scalar(1.0f));
  h.store(at_ms(0), 0, rgb, flags, disparity);
  const StoredFrame* f = h.nearest(at_ms(0), 0.0);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->rgb.data, rgb.data);
  EXPECT_EQ(f->flags.data, flags.data);
  EXPECT_EQ(f->disparity.data, disparity.data);
  // The stored frame holds its own reference: it outlives the caller's.
  rgb.release();
  EXPECT_FLOAT_EQ(f->rgb.at<cv::Vec3f>(0, 0)[0], 0.25f);
}

TEST(FrameHistory, EvictsByWindowAndCapacity) {
  FrameHistory h(0.6, 3, 0.0);
  for (int i = 0; i < 10; ++i) store(h, 100 * i, i);
  EXPECT_EQ(h.size(), 3u);
  EXPECT_EQ(h.nearest(at_ms(0), 10.0)->index, 7);  // the oldest kept
  FrameHistory w(0.25, 100, 0.0);
  for (int i = 0; i < 10; ++i) store(w, 100 * i, i);
  EXPECT_EQ(w.size(), 3u);  // 700, 800, 900 are within 0.25 s of 900
}

TEST(FrameHistory, SkipsFramesCloserThanMinInterval) {
  FrameHistory h(1.0, 16, 0.05);
  for (int i = 0; i < 10; ++i) store(h, 10 * i, i);
  EXPECT_EQ(h.size(), 2u);  // 0 and 50 ms
  h.clear();
  EXPECT_EQ(h.size(), 0u);
  EXPECT_FALSE(h.newest_t().has_value());
}

}  // namespace
}  // namespace probeless::shadow
