#include "probeless/bounded_queue.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace probeless::publish {
namespace {

using namespace std::chrono_literals;
using Q = BoundedQueue<int>;

TEST(BoundedQueue, DropsTheOldestWhenFull) {
  Q q(3);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(q.push_or_drop_oldest(i), Q::Push::Ok);
  EXPECT_EQ(q.push_or_drop_oldest(3), Q::Push::DroppedOldest);
  EXPECT_EQ(q.push_or_drop_oldest(4), Q::Push::DroppedOldest);
  EXPECT_EQ(q.size(), 3u);
  EXPECT_EQ(q.dropped(), 2u);
  for (int expected : {2, 3, 4}) EXPECT_EQ(q.pop_for(0ms), expected);
  EXPECT_FALSE(q.pop_for(1ms));
}

TEST(BoundedQueue, PushWaitBlocksUntilThereIsRoom) {
  Q q(1);
  ASSERT_EQ(q.push_wait(1), Q::Push::Ok);
  std::atomic<bool> pushed{false};
  std::thread producer([&] {
    q.push_wait(2);
    pushed = true;
  });
  // The producer cannot finish before the consumer takes item 1.
  EXPECT_EQ(q.pop_for(1000ms), 1);
  EXPECT_EQ(q.pop_for(5000ms), 2);
  producer.join();
  EXPECT_TRUE(pushed);
  EXPECT_EQ(q.dropped(), 0u);
}

TEST(BoundedQueue, CloseDrainsThenEnds) {
  Q q(4);
  q.push_or_drop_oldest(1);
  q.push_or_drop_oldest(2);
  q.close();
  EXPECT_EQ(q.push_or_drop_oldest(3), Q::Push::Closed);
  EXPECT_EQ(q.push_wait(3), Q::Push::Closed);
  EXPECT_FALSE(q.closed_and_empty());
  EXPECT_EQ(q.pop_for(0ms), 1);
  EXPECT_EQ(q.pop_for(0ms), 2);
  EXPECT_FALSE(q.pop_for(1000ms));  // returns at once: closed
  EXPECT_TRUE(q.closed_and_empty());
}

TEST(BoundedQueue, CloseWakesABlockedProducer) {
  Q q(1);
  q.push_wait(1);
  Q::Push result = Q::Push::Ok;
  std::thread producer([&] { result = q.push_wait(2); });
  q.close();
  producer.join();
  EXPECT_EQ(result, Q::Push::Closed);
}

TEST(BoundedQueue, CapacityIsAtLeastOne) {
  Q q(0);
  EXPECT_EQ(q.capacity(), 1u);
}

}  // namespace
}  // namespace probeless::publish
