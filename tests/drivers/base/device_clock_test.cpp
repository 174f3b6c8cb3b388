#include "base/device_clock.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>

namespace probeless::drivers {
namespace {

using std::chrono::milliseconds;
using std::chrono::nanoseconds;

const TimePoint kEpoch = *parse_iso8601_utc("2026-06-21T12:00:00Z");

double ms_between(TimePoint a, TimePoint b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

TEST(DeviceClock, TheSmallestDelayDefinesTheOffset) {
  DeviceClock clock;
  // Device ticks every 40 ms from 5 s; the host receives each after 3 ms, one after 20 ms.
  const std::int64_t start = 5'000'000'000;
  const int delay_ms[] = {3, 20, 3, 3};
  std::vector<TimePoint> t;
  for (int i = 0; i < 4; ++i) {
    const std::int64_t dev = start + i * 40'000'000LL;
    const TimePoint host = kEpoch + milliseconds(40 * i + delay_ms[i]);
    t.push_back(clock.to_utc(dev, host));
  }
  EXPECT_EQ(t[0], kEpoch + milliseconds(3));
  // The late frame keeps the device's spacing (moved by 17/256 ms at most), not the host's.
  EXPECT_NEAR(ms_between(t[0], t[1]), 40.0, 0.1);
  EXPECT_NEAR(ms_between(t[2], t[3]), 40.0, 0.1);
}

TEST(DeviceClock, FollowsASlowDeviceClock) {
  DeviceClock clock;
  // The device's clock runs 100 ppm slow: its offset to the host grows 4 us per frame.
  TimePoint t;
  for (int i = 0; i <= 5000; ++i) {
    const std::int64_t dev = static_cast<std::int64_t>(i * 40'000'000.0 * (1 - 1e-4));
    t = clock.to_utc(dev, kEpoch + milliseconds(40 * i + 2));
  }
  const double error_ms = ms_between(kEpoch + milliseconds(40 * 5000 + 2), t);
  EXPECT_LT(std::abs(error_ms), 2.0);  // not the 20 ms a fixed offset would be behind
}

TEST(DeviceClock, StaysStrictlyIncreasingAcrossAResetAndABackwardsHostStep) {
  DeviceClock clock;
  const TimePoint a = clock.to_utc(1'000'000'000, kEpoch);
  clock.reset();  // reopened device: its counter restarted at 0, and the host clock stepped back 1 s
  const TimePoint b = clock.to_utc(0, kEpoch - milliseconds(1000));
  EXPECT_GT(b, a);
  const TimePoint c = clock.to_utc(40'000'000, kEpoch - milliseconds(960));
  EXPECT_GT(c, b);
}

TEST(MonotonicNs, IsTheSteadyClockOfTheHost) {
  // CLOCK_MONOTONIC is what V4L2 and GPIO stamp events with; on Linux the
  // steady clock reads it too, so the two agree to well within a second (a
  // wall clock would differ by decades).
  const std::int64_t a = monotonic_ns();
  const auto steady =
      std::chrono::duration_cast<nanoseconds>(std::chrono::steady_clock::now().time_since_epoch());
  const std::int64_t b = monotonic_ns();
  EXPECT_LE(a, b);
  EXPECT_LT(std::llabs(steady.count() - a), 1'000'000'000LL);
}

}  // namespace
}  // namespace probeless::drivers
