#include "probeless/mat_pool.hpp"

#include <gtest/gtest.h>

using namespace probeless;

TEST(MatPool, HandsBackABufferOnceItsHolderLetsGo) {
  MatPool pool(4);
  cv::Mat a = pool.take({8, 6}, CV_32FC3);
  const uchar* data = a.data;
  a.release();
  const cv::Mat b = pool.take({8, 6}, CV_32FC3);
  EXPECT_EQ(b.data, data);
  EXPECT_EQ(pool.size(), 1u);
}

TEST(MatPool, NeverHandsOutABufferSomeoneStillHolds) {
  MatPool pool(4);
  const cv::Mat a = pool.take({8, 6}, CV_32FC3);
  cv::Mat shared = a;  // a second holder, as a frame history keeps a frame's images
  const cv::Mat b = pool.take({8, 6}, CV_32FC3);
  EXPECT_NE(b.data, a.data);
  EXPECT_EQ(pool.size(), 2u);
}

TEST(MatPool, MatchesSizeAndType) {
  MatPool pool(4);
  pool.take({8, 6}, CV_32FC3);  // dropped at once: free again
  const cv::Mat other_type = pool.take({8, 6}, CV_8UC1);
  const cv::Mat other_size = pool.take({4, 3}, CV_32FC3);
  EXPECT_EQ(other_type.size(), cv::Size(8, 6));
  EXPECT_EQ(other_type.type(), CV_8UC1);
  EXPECT_EQ(other_size.size(), cv::Size(4, 3));
  EXPECT_EQ(pool.size(), 3u);
}

TEST(MatPool, PastCapacityAllocatesWithoutKeeping) {
  MatPool pool(1);
  const cv::Mat a = pool.take({8, 6}, CV_32F);
  const cv::Mat b = pool.take({8, 6}, CV_32F);
  EXPECT_NE(a.data, b.data);
  EXPECT_EQ(pool.size(), 1u);
}

TEST(MatPool, FullPoolReplacesAFreeBufferOfAnotherShape) {
  MatPool pool(1);
  pool.take({8, 6}, CV_32F);
  cv::Mat b = pool.take({4, 3}, CV_32F);
  const uchar* data = b.data;
  b.release();
  EXPECT_EQ(pool.size(), 1u);
  EXPECT_EQ(pool.take({4, 3}, CV_32F).data, data);  // the new shape is the one kept
}
