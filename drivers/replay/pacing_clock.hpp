// The clock a replay is paced by. The real one is std::chrono::steady_clock;
// tests substitute a fake that advances only when slept on.
#pragma once

#include <chrono>
#include <memory>

namespace probeless::drivers {

class PacingClock {
 public:
  virtual ~PacingClock() = default;
  // Monotonic time since an arbitrary epoch.
  virtual std::chrono::nanoseconds now() = 0;
  // Sleeps until `deadline` (a value of now()); false when interrupted first.
  virtual bool sleep_until(std::chrono::nanoseconds deadline) = 0;
  // Wakes any sleeper, now and in future (used to stop the daemon promptly).
  virtual void interrupt() = 0;
};

std::shared_ptr<PacingClock> make_steady_pacing_clock();

}  // namespace probeless::drivers
