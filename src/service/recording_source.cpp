#include "recording_source.hpp"

namespace probeless::service {

RecordingSource::RecordingSource(std::unique_ptr<FrameSource> inner, std::filesystem::path dir,
                                 RecordingWriteOptions options, SourceLogFn log, std::size_t queue)
    : inner_(std::move(inner)), dir_(std::move(dir)), options_(options), log_(std::move(log)), queue_(queue) {
  thread_ = std::thread([this] { write_loop(); });
}

RecordingSource::~RecordingSource() {
  queue_.close();  // the writer drains what is queued, then stops
  thread_.join();
  if (log_)
    log_(not_recorded_ ? SourceLogLevel::Warning : SourceLogLevel::Info,
         "record " + dir_.string() + ": " + std::to_string(recorded_) + " frames recorded, " +
             std::to_string(not_recorded_) + " not recorded (" + std::to_string(overflowed_) +
             " left out because the disk did not keep up)");
}

std::string RecordingSource::describe() const {
  return inner_->describe() + ", recording to " + dir_.string();
}

SourceStats RecordingSource::stats() const {
  SourceStats s = inner_->stats();
  s.errors += not_recorded_;
  return s;
}

std::optional<Frame> RecordingSource::next() {
  std::optional<Frame> frame = inner_->next();
  if (!frame) return frame;
  ++taken_;
  // The images are shared, not copied: nothing downstream writes into a frame.
  if (queue_.push_or_drop_oldest(*frame) == publish::BoundedQueue<Frame>::Push::DroppedOldest) {
    ++not_recorded_;
    ++overflowed_;  // logged by the writer thread
  }
  return frame;
}

void RecordingSource::flush() {
  while (recorded_ + not_recorded_ < taken_) std::this_thread::sleep_for(std::chrono::milliseconds(2));
}

// Logs an error once, and again only when it changes (a full disk fails every frame).
void RecordingSource::report(const std::string& error) {
  if (error == last_error_) return;
  last_error_ = error;
  if (log_) log_(SourceLogLevel::Error, "record " + dir_.string() + ": " + error);
}

// Says how many frames the queue left out: at the first, then at most every
// 10 s while more are (a disk that cannot keep up drops frames all along).
void RecordingSource::report_overflow() {
  const std::uint64_t n = overflowed_;
  const auto now = std::chrono::steady_clock::now();
  if (n == overflow_logged_ || (overflow_logged_ > 0 && now - overflow_logged_at_ < std::chrono::seconds(10)))
    return;
  if (log_)
    log_(SourceLogLevel::Warning, "record " + dir_.string() + ": the disk does not keep up: " +
                                      std::to_string(n) + " frames left out so far (STATUS source_errors)");
  overflow_logged_ = n;
  overflow_logged_at_ = now;
}

// Lists the frames the writer still has queued (threads > 1) when no frame
// came for a while: a stopped or quiet source's frames are listed too. (At a
// camera's rate the writer lists frames as their images are synced.)
void RecordingSource::list_queued() {
  if (!writer_) return;
  try {
    writer_->flush();
  } catch (const std::exception& e) {
    ++not_recorded_;
    report(e.what());
  }
  recorded_ = writer_->frames_written();
}

void RecordingSource::write_loop() {
  for (;;) {
    std::optional<Frame> frame = queue_.pop_for(std::chrono::milliseconds(100));
    if (!frame) {
      list_queued();
      if (queue_.closed_and_empty()) return;
      continue;
    }
    report_overflow();
    try {
      if (!writer_) writer_ = std::make_unique<RecordingWriter>(dir_, inner_->rig(), options_);
      writer_->write(*frame);
      recorded_ = writer_->frames_written();
      if (!last_error_.empty() && log_)
        log_(SourceLogLevel::Info, "record " + dir_.string() + ": writing again");
      last_error_.clear();
    } catch (const std::exception& e) {
      ++not_recorded_;
      report(e.what());
    }
  }
}

}  // namespace probeless::service
