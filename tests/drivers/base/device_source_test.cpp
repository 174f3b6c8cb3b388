#include "drivers/base/scripted_device.hpp"

#include <gtest/gtest.h>

namespace probeless {
namespace {

using std::chrono::milliseconds;
using test::Connection;
using test::ScriptedDevice;

ReconnectPolicy quick_policy() {
  return ReconnectPolicy{milliseconds(2), milliseconds(16), milliseconds(30)};
}

TEST(DeviceSource, NumbersFramesAndStampsTheHostTime) {
  ScriptedDevice source({{0, 3, false}, {0, 1, false}}, quick_policy());
  EXPECT_EQ(source.state(), SourceState::Reconnecting);  // nothing opened yet
  for (int i = 0; i < 3; ++i) {
    const auto f = source.next();
    ASSERT_TRUE(f);
    EXPECT_EQ(f->index, i);
    EXPECT_TRUE(f->host_time);
    EXPECT_FALSE(f->after_gap);
    EXPECT_EQ(source.state(), SourceState::Streaming);
  }
  EXPECT_EQ(source.stats().frames, 3u);
  EXPECT_EQ(source.stats().reconnects, 0u);
}

TEST(DeviceSource, ALostDeviceIsReopenedAndTheFirstFrameAfterItFlagsTheGap) {
  ScriptedDevice source({{0, 2, false}, {3, 2, false}}, quick_policy());
  std::vector<Frame> frames;
  for (int i = 0; i < 4; ++i) frames.push_back(*source.next());
  EXPECT_FALSE(frames[1].after_gap);
  EXPECT_TRUE(frames[2].after_gap);
  EXPECT_FALSE(frames[3].after_gap);
  EXPECT_EQ(frames[3].index, 3);  // numbering continues across the gap
  EXPECT_EQ(source.stats().reconnects, 1u);
  EXPECT_EQ(source.closes, 1);
  // One open, then three failed reopen attempts and the successful one.
  ASSERT_EQ(source.state_at_open.size(), 5u);
  EXPECT_EQ(source.state_at_open[1], SourceState::Reconnecting);
  ASSERT_FALSE(source.messages.empty());
  EXPECT_NE(source.messages[0].find("device lost (cable pulled)"), std::string::npos);
  EXPECT_NE(source.messages.back().find("reconnected"), std::string::npos);
}

TEST(DeviceSource, ReopenAttemptsBackOffExponentiallyUpToTheLimit) {
  ScriptedDevice source({{7, 1, false}}, quick_policy());
  ASSERT_TRUE(source.next());
  ASSERT_EQ(source.open_attempts.size(), 8u);
  // The waits after failures 1..7 are at least 2, 4, 8, 16, 16, 16, 16 ms.
  const int expected_ms[] = {2, 4, 8, 16, 16, 16, 16};
  for (int i = 0; i < 7; ++i)
    EXPECT_GE(source.open_attempts[i + 1] - source.open_attempts[i], milliseconds(expected_ms[i]))
        << "attempt " << i + 1;
  // A repeated failure is logged once.
  EXPECT_EQ(source.messages.size(), 1u);
}

TEST(DeviceSource, ADeviceThatStopsSendingCountsAsLost) {
  ScriptedDevice source({{0, 1, true}, {0, 1, false}}, quick_policy());
  ASSERT_TRUE(source.next());
  const auto f = source.next();  // waits out frame_timeout, then reopens
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->after_gap);
  EXPECT_EQ(source.stats().reconnects, 1u);
  EXPECT_NE(source.messages[0].find("no frame for 30 ms"), std::string::npos);
}

TEST(DeviceSource, ADeviceSendingOnlyIncompleteFramesIsNotLost) {
  ScriptedDevice source({{0, 1, true, true}}, quick_policy());
  ASSERT_TRUE(source.next());
  std::thread stopper([&] {
    std::this_thread::sleep_for(milliseconds(150));  // five frame timeouts
    source.stop();
  });
  EXPECT_FALSE(source.next());
  stopper.join();
  EXPECT_EQ(source.closes, 0);
  EXPECT_EQ(source.state(), SourceState::Streaming);
}

TEST(DeviceSource, AConfigurationErrorEndsTheSource) {
  ScriptedDevice source({{0, 1, false}}, quick_policy());
  source.throw_config_error = true;
  EXPECT_THROW(source.next(), std::invalid_argument);
}

TEST(DeviceSource, StopMakesNextReturnAtOnce) {
  ScriptedDevice source({{1000000, 0, false}}, quick_policy());
  std::thread stopper([&] {
    std::this_thread::sleep_for(milliseconds(20));
    source.stop();
  });
  EXPECT_FALSE(source.next());
  stopper.join();
}

}  // namespace
}  // namespace probeless
