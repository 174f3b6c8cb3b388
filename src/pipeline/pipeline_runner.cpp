// run_jobs on `threads` threads of its own. Each thread takes the next job
// (the input is read by one thread at a time, so a source that blocks holds
// up no preparation), prepares it, waits for its turn, and finishes it: the
// turns go in input order, and the oldest job in flight never waits, so the
// run always progresses. At most `threads` jobs are in flight. OpenCV's own
// parallel loops (StereoSGBM's stripes, the normals' rows) run on its TBB
// pool from whichever thread calls them.
#include "probeless/pipeline_runner.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace probeless {

namespace {

class JobRun {
 public:
  JobRun(const std::function<std::shared_ptr<void>()>& next, const std::function<void(void*)>& prepare,
         const std::function<void(void*)>& finish)
      : next_(next), prepare_(prepare), finish_(finish) {}

  void work() {
    for (;;) {
      std::uint64_t turn = 0;
      std::shared_ptr<void> job = take(turn);
      if (!job) return;
      if (!guarded([&] { prepare_(job.get()); })) return;
      if (!wait_for_turn(turn)) return;
      if (!guarded([&] { finish_(job.get()); })) return;
      {
        std::lock_guard lock(order_mutex_);
        ++finished_;
      }
      turn_cv_.notify_all();
    }
  }

  void rethrow_if_failed() const {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  // The next job and its turn; null when the input ended or the run failed.
  std::shared_ptr<void> take(std::uint64_t& turn) {
    std::lock_guard lock(input_mutex_);
    if (ended_ || failed_) return nullptr;
    std::shared_ptr<void> job;
    if (!guarded([&] { job = next_(); })) return nullptr;
    if (!job) {
      ended_ = true;
      return nullptr;
    }
    turn = taken_++;
    return job;
  }

  bool wait_for_turn(std::uint64_t turn) {
    std::unique_lock lock(order_mutex_);
    turn_cv_.wait(lock, [&] { return finished_ == turn || failed_; });
    return !failed_;
  }

  // Runs step; on an exception records the first one and stops every thread.
  template <class Step>
  bool guarded(Step&& step) {
    try {
      step();
      return true;
    } catch (...) {
      std::lock_guard lock(order_mutex_);
      if (!error_) error_ = std::current_exception();
      failed_ = true;
    }
    turn_cv_.notify_all();
    return false;
  }

  const std::function<std::shared_ptr<void>()>& next_;
  const std::function<void(void*)>& prepare_;
  const std::function<void(void*)>& finish_;
  std::mutex input_mutex_;  // next() one call at a time
  bool ended_ = false;      // guarded by input_mutex_
  std::uint64_t taken_ = 0;
  std::mutex order_mutex_;
  std::condition_variable turn_cv_;
  std::uint64_t finished_ = 0;  // guarded by order_mutex_
  std::atomic<bool> failed_{false};
  std::exception_ptr error_;
};

}  // namespace

void run_jobs(int threads, const std::function<std::shared_ptr<void>()>& next,
              const std::function<void(void*)>& prepare, const std::function<void(void*)>& finish) {
  if (threads <= 1) {
    while (std::shared_ptr<void> job = next()) {
      prepare(job.get());
      finish(job.get());
    }
    return;
  }
  JobRun run(next, prepare, finish);
  std::vector<std::thread> workers;
  for (int i = 1; i < threads; ++i) workers.emplace_back([&] { run.work(); });
  run.work();  // the calling thread is one of them
  for (auto& w : workers) w.join();
  run.rethrow_if_failed();
}

namespace {

using Clock = std::chrono::steady_clock;

struct FrameJob {
  Frame frame;
  Clock::time_point received;
  std::uint64_t sequence = 0;
  std::shared_ptr<PreparedFrame> prepared;
};

}  // namespace

void run_frames(Pipeline& pipeline, const std::function<std::optional<Frame>()>& next,
                const std::function<void(RunReport)>& sink) {
  std::uint64_t sequence = pipeline.frames_finished();
  run_jobs<FrameJob>(
      pipeline.threads(),
      [&]() -> std::optional<FrameJob> {
        std::optional<Frame> f = next();
        if (!f) return std::nullopt;
        return FrameJob{std::move(*f), Clock::now(), sequence++, nullptr};
      },
      [&](FrameJob& job) { job.prepared = pipeline.prepare(job.frame, job.sequence); },
      [&](FrameJob& job) {
        FrameReport report = pipeline.finish(*job.prepared);
        job.prepared.reset();  // its images are no longer needed while the sink runs
        const double latency = std::chrono::duration<double, std::milli>(Clock::now() - job.received).count();
        sink(RunReport{job.frame, report, latency});
      });
}

}  // namespace probeless
