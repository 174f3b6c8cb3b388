// Events a test hands to a reader thread in order, as the OS would deliver
// them: the shared core of the scripted GPIO edge reader and USB transport.
#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <vector>

namespace probeless::drivers::test {

template <typename Event>
class ScriptedEvents {
 public:
  // The reader's side: what was pushed since its last call, after waiting
  // up to `timeout` for something.
  std::vector<Event> wait(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    cv_.wait_for(lock, timeout, [&] { return !pending_.empty(); });
    std::vector<Event> out(pending_.begin(), pending_.end());
    pending_.clear();
    ++waits_;
    waited_.notify_all();
    return out;
  }
  void push(std::vector<Event> events) {
    std::lock_guard lock(mutex_);
    pending_.insert(pending_.end(), events.begin(), events.end());
    cv_.notify_all();
  }
  // Returns once the reader has taken everything pushed and read again (so
  // it has handled what it took).
  void drain() {
    std::unique_lock lock(mutex_);
    const int target = waits_ + 2;
    waited_.wait(lock, [&] { return waits_ >= target && pending_.empty(); });
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_, waited_;
  std::deque<Event> pending_;
  int waits_ = 0;
};

}  // namespace probeless::drivers::test
