#include "replay/pacing_clock.hpp"

#include <condition_variable>
#include <mutex>

namespace probeless::drivers {
namespace {

class SteadyPacingClock : public PacingClock {
 public:
  std::chrono::nanoseconds now() override { return std::chrono::steady_clock::now().time_since_epoch(); }

  bool sleep_until(std::chrono::nanoseconds deadline) override {
    std::unique_lock lock(mutex_);
    const std::chrono::steady_clock::time_point until{deadline};
    return !cv_.wait_until(lock, until, [&] { return interrupted_; });
  }

  void interrupt() override {
    std::lock_guard lock(mutex_);
    interrupted_ = true;
    cv_.notify_all();
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool interrupted_ = false;
};

}  // namespace

std::shared_ptr<PacingClock> make_steady_pacing_clock() { return std::make_shared<SteadyPacingClock>(); }

}  // namespace probeless::drivers
