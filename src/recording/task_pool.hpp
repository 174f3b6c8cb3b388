// A fixed set of threads running submitted tasks in order of submission:
// the recording writer encodes and syncs a frame's images on them.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <mutex>
#include <thread>
#include <vector>

namespace probeless {

class TaskPool {
 public:
  explicit TaskPool(int threads);
  ~TaskPool();  // runs what was submitted, then joins
  TaskPool(const TaskPool&) = delete;
  TaskPool& operator=(const TaskPool&) = delete;

  // The future carries the task's exception, if it throws.
  std::future<void> submit(std::function<void()> task);

 private:
  void run();

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::packaged_task<void()>> tasks_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace probeless
