// Record mode (probelessd --record DIR): a source whose frames are also written
// to a recording (recording-v1, crash-safe) on a thread of their own. The
// frames go on to the pipeline unchanged and at once: a slow, full or
// unwritable disk costs recorded frames (logged with their count, at most
// every 10 s while it goes on and in a summary at the end, and counted in
// STATUS source_errors), never live ones.
#pragma once

#include "probeless/bounded_queue.hpp"
#include "probeless/frame_source.hpp"
#include "probeless/recording.hpp"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <memory>
#include <thread>

namespace probeless::service {

class RecordingSource : public FrameSource {
 public:
  // `queue`: frames waiting for the disk before the oldest is dropped.
  RecordingSource(std::unique_ptr<FrameSource> inner, std::filesystem::path dir,
                  RecordingWriteOptions options, SourceLogFn log, std::size_t queue = 16);
  ~RecordingSource() override;

  const Rig& rig() const override { return inner_->rig(); }
  std::optional<Frame> next() override;
  SourceState state() const override { return inner_->state(); }
  std::string describe() const override;
  // The inner source's, with the frames that could not be recorded as errors.
  SourceStats stats() const override;
  void stop() override { inner_->stop(); }

  std::uint64_t recorded() const { return recorded_; }
  std::uint64_t not_recorded() const { return not_recorded_; }
  // Waits until every frame taken so far has been written or given up.
  void flush();

 private:
  void write_loop();
  void list_queued();
  void report(const std::string& error);
  void report_overflow();

  std::unique_ptr<FrameSource> inner_;
  std::filesystem::path dir_;
  RecordingWriteOptions options_;
  SourceLogFn log_;
  publish::BoundedQueue<Frame> queue_;
  std::unique_ptr<RecordingWriter> writer_;
  std::string last_error_;                    // the writer thread's
  std::atomic<std::uint64_t> overflowed_{0};  // frames dropped from the queue, in all
  std::uint64_t overflow_logged_ = 0;         // of which the log has told (the writer thread's)
  std::chrono::steady_clock::time_point overflow_logged_at_{};
  std::atomic<std::uint64_t> taken_{0}, recorded_{0}, not_recorded_{0};
  std::thread thread_;
};

}  // namespace probeless::service
