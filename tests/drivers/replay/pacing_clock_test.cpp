#include "replay/pacing_clock.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace probeless {
namespace {

TEST(SteadyPacingClock, SleepsUntilADeadlineInThePast) {
  auto clock = drivers::make_steady_pacing_clock();
  const auto t = clock->now();
  EXPECT_TRUE(clock->sleep_until(t - std::chrono::seconds(1)));
  EXPECT_GE(clock->now(), t);
}

TEST(SteadyPacingClock, InterruptWakesASleeper) {
  auto clock = drivers::make_steady_pacing_clock();
  bool result = true;
  std::thread sleeper([&] { result = clock->sleep_until(clock->now() + std::chrono::hours(1)); });
  clock->interrupt();
  sleeper.join();  // returns at once instead of after an hour
  EXPECT_FALSE(result);
  EXPECT_FALSE(clock->sleep_until(clock->now() + std::chrono::hours(1)));  // stays interrupted
}

}  // namespace
}  // namespace probeless
