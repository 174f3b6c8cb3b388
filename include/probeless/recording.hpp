// Recordings (format illum-recording, version 1; see docs/recording-v1.md):
// reading for replay, writing for record and synth.
#pragma once

#include "probeless/error.hpp"
#include "probeless/frame.hpp"
#include "probeless/rig.hpp"

#include <deque>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace probeless {

// One line of frames.jsonl.
struct FrameEntry {
  std::int64_t index = 0;
  TimePoint t;
  std::string left;  // path relative to the recording directory
  std::string right;
  std::optional<std::string> disparity;
  std::optional<double> pan_deg;
  std::optional<double> tilt_deg;
  std::optional<double> exposure_us;  // the camera's, when it said (live recordings)
  std::optional<double> gain_db;
  int line = 0;  // line number in frames.jsonl (1-based)
};

// Parses recording.json text. Throws InputError naming `file` and the key.
Rig parse_rig_json(const std::string& text, const std::string& file);
// Parses one line of frames.jsonl (line = its 1-based number in `file`).
// Throws InputError naming `file`, the line and the key.
FrameEntry parse_frame_entry(const std::string& line_text, const std::string& file, int line);
// Serialises a rig to recording.json text (pretty-printed).
std::string rig_to_json(const Rig& rig);

// Reads a recording directory. The index (recording.json and frames.jsonl) is
// read and validated by open(); images are read by load(), one frame at a time.
// Every problem is an InputError naming the file and, where there is one, the line.
class RecordingReader {
 public:
  explicit RecordingReader(std::filesystem::path dir);

  const std::filesystem::path& dir() const { return dir_; }
  const Rig& rig() const { return rig_; }
  const std::vector<FrameEntry>& entries() const { return entries_; }
  std::size_t size() const { return entries_.size(); }

  // Loads frame i (0-based position in frames.jsonl): images are converted to
  // RGB order, disparity to CV_32F pixels with NaN for invalid.
  Frame load(std::size_t i) const;

 private:
  std::filesystem::path dir_;
  Rig rig_;
  std::vector<FrameEntry> entries_;
};

// Disparity (CV_32F px, NaN = invalid) as recording-v1 stores it: 16-bit
// round(d * scale), `invalid` where d is not finite, rounds to <= 0, above
// 65535 or onto the invalid value itself.
cv::Mat encode_disparity(const cv::Mat& disparity, const DisparityEncoding& encoding);

struct RecordingWriteOptions {
  // Crash-safe: every image is written to a temporary name, synced and renamed
  // (and its directory synced) before the frame's line is appended to
  // frames.jsonl with one write and synced, so a recorder killed at any
  // moment leaves only complete frames listed. recording.json is written the
  // same way. Costs a few disk syncs per frame.
  bool synced = false;
  int png_level = 3;  // PNG compression, 0 (fastest, largest) to 9
  // Synced recordings: threads that encode, write and sync the images (each
  // image a task), so a frame's syncs overlap the next frames' encoding.
  // Above 1, write() returns once the frame is queued: frames whose images
  // are all synced are listed in order, several lines in one write and sync
  // (and one sync of each image directory), and at most 2 x threads + 2
  // frames wait. flush() (and the destructor) lists every queued frame.
  int threads = 1;
};

// What record mode writes with (probelessd --record and probeless record, one
// path): crash-safe, PNG level 0 (no compression: the encoding is then mostly
// the copy and checksums, ~1.8 MB a 640x480 frame) on two image threads,
// whose syncs overlap (bench: BM_RecordingWriter).
inline constexpr RecordingWriteOptions kRecordModeOptions{true, 0, 2};

class TaskPool;

// Writes a recording directory, frame by frame. Images are written as PNG.
class RecordingWriter {
 public:
  // Creates dir (and left/, right/, disparity/ as needed) and writes recording.json.
  RecordingWriter(std::filesystem::path dir, const Rig& rig, RecordingWriteOptions options = {});
  // Appends a frame: writes its images and a line of frames.jsonl (flushed).
  // t must be strictly after the previous frame's. Disparity (CV_32F px, NaN =
  // invalid) is written only when the rig has a DisparityEncoding.
  // With threads > 1 an error of an earlier queued frame may surface here (or
  // in flush()): each exception is one frame not listed.
  void write(const Frame& frame);
  // Lists every queued frame (threads > 1); throws the first error, if any.
  void flush();
  // Frames listed in frames.jsonl.
  std::size_t frames_written() const { return listed_; }

  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

 private:
  struct Queued;
  void write_image(const std::filesystem::path& path, const cv::Mat& image) const;
  void append_line(const std::string& line) const;
  void sync_image_dirs(bool disparity) const;
  void queue(const Frame& frame, const std::string& name, std::string line, bool disparity);
  void list_done(bool all);

  std::filesystem::path dir_;
  Rig rig_;
  RecordingWriteOptions options_;
  std::size_t count_ = 0;   // frames accepted (their images' numbers)
  std::size_t listed_ = 0;  // of which listed
  std::optional<TimePoint> last_t_;
  std::unique_ptr<TaskPool> pool_;  // threads > 1
  std::unique_ptr<std::deque<Queued>> queued_;
};

}  // namespace probeless
