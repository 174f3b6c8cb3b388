// A pacing clock that never really sleeps: sleeping advances it to the deadline
// and records the deadline.
#pragma once

#include "replay/pacing_clock.hpp"

#include <vector>

namespace probeless::test {

class FakePacingClock : public drivers::PacingClock {
 public:
  std::chrono::nanoseconds now() override { return now_; }
  bool sleep_until(std::chrono::nanoseconds deadline) override {
    if (interrupted_) return false;
    sleeps.push_back(deadline);
    if (deadline > now_) now_ = deadline;
    return true;
  }
  void interrupt() override { interrupted_ = true; }
  void advance(std::chrono::nanoseconds d) { now_ += d; }

  std::vector<std::chrono::nanoseconds> sleeps;

 private:
  std::chrono::nanoseconds now_{std::chrono::seconds(1000)};
  bool interrupted_ = false;
};

}  // namespace probeless::test
