// RecordingWriter: writes recording-v1 incrementally, so a stopped recorder
// leaves a valid recording of every frame written so far.
#include "probeless/recording.hpp"

#include "recording/png_file.hpp"
#include "recording/task_pool.hpp"

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

namespace probeless {

namespace fs = std::filesystem;

namespace {

std::string frame_name(std::size_t n) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06zu.png", n);
  return buf;
}

[[noreturn]] void fail(const fs::path& path, const std::string& what) {
  throw InputError(path.string(), 0, what + (errno ? std::string(": ") + std::strerror(errno) : ""));
}

// fsync on a read-only descriptor is enough on Linux (for files and directories).
void sync_path(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(path, "cannot open to sync");
  const int r = ::fsync(fd);
  ::close(fd);
  if (r != 0) fail(path, "cannot sync");
}

// Writes `text` to path.tmp, syncs it and renames it into place.
void write_file_synced(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc | std::ios::binary);
    out << text;
    out.flush();
    if (!out) fail(tmp, "cannot write");
  }
  sync_path(tmp);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) fail(path, "cannot rename into place");
  sync_path(path.parent_path());
}

}  // namespace

cv::Mat encode_disparity(const cv::Mat& disparity, const DisparityEncoding& encoding) {
  cv::Mat raw(disparity.size(), CV_16UC1);
  const auto invalid = static_cast<std::uint16_t>(encoding.invalid);
  for (int y = 0; y < raw.rows; ++y) {
    const auto* in = disparity.ptr<float>(y);
    auto* out = raw.ptr<std::uint16_t>(y);
    for (int x = 0; x < raw.cols; ++x) {
      const double v = std::round(static_cast<double>(in[x]) * encoding.scale);
      out[x] = (!std::isfinite(in[x]) || v <= 0 || v > 65535 || v == invalid) ? invalid
                                                                              : static_cast<std::uint16_t>(v);
    }
  }
  return raw;
}

// A frame whose images are being written on the pool, and its line.
struct RecordingWriter::Queued {
  std::vector<std::future<void>> images;
  std::string line;
  bool disparity = false;
  bool done() const {
    for (const auto& f : images)
      if (f.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return false;
    return true;
  }
};

RecordingWriter::RecordingWriter(fs::path dir, const Rig& rig, RecordingWriteOptions options)
    : dir_(std::move(dir)), rig_(rig), options_(options) {
  if (options_.synced && options_.threads > 1) {
    pool_ = std::make_unique<TaskPool>(options_.threads);
    queued_ = std::make_unique<std::deque<Queued>>();
  }
  std::error_code ec;
  for (const char* sub : {"left", "right", "disparity"}) {
    if (std::string(sub) == "disparity" && !rig_.disparity) continue;
    fs::create_directories(dir_ / sub, ec);
    if (ec) throw InputError((dir_ / sub).string(), 0, "cannot create the directory: " + ec.message());
  }
  if (options_.synced) {
    // frames.jsonl first: a recording.json in place means its index exists too.
    write_file_synced(dir_ / "frames.jsonl", "");
    write_file_synced(dir_ / "recording.json", rig_to_json(rig_));
    return;
  }
  {
    std::ofstream out(dir_ / "recording.json", std::ios::trunc);
    out << rig_to_json(rig_);
    if (!out) throw InputError((dir_ / "recording.json").string(), 0, "cannot write");
  }
  std::ofstream(dir_ / "frames.jsonl", std::ios::trunc);
}

RecordingWriter::~RecordingWriter() {
  try {
    flush();
  } catch (...) {  // a frame that failed is not listed; the rest are
  }
  pool_.reset();  // joins the threads before the queue goes
}

// `image`: RGB views or 16-bit disparity, as PNG stores them.
void RecordingWriter::write_image(const fs::path& path, const cv::Mat& image) const {
  if (!options_.synced) {
    write_png_file(path, image, options_.png_level, false);
    return;
  }
  const fs::path tmp = path.string() + ".tmp";
  write_png_file(tmp, image, options_.png_level, true);
  errno = 0;
  if (std::rename(tmp.c_str(), path.c_str()) != 0) fail(path, "cannot rename into place");
}

void RecordingWriter::append_line(const std::string& line) const {
  const fs::path index = dir_ / "frames.jsonl";
  errno = 0;
  if (!options_.synced) {
    std::ofstream out(index, std::ios::app);
    out << line;
    out.flush();
    if (!out) throw InputError(index.string(), static_cast<int>(listed_ + 1), "cannot append");
    return;
  }
  const int fd = ::open(index.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0) fail(index, "cannot open to append");
  // One write: a line is appended whole or not at all.
  const ssize_t n = ::write(fd, line.data(), line.size());
  const int synced = n == static_cast<ssize_t>(line.size()) ? ::fdatasync(fd) : -1;
  ::close(fd);
  if (synced != 0)
    throw InputError(index.string(), static_cast<int>(listed_ + 1),
                     std::string("cannot append: ") + std::strerror(errno ? errno : EIO));
}

void RecordingWriter::sync_image_dirs(bool disparity) const {
  sync_path(dir_ / "left");
  sync_path(dir_ / "right");
  if (disparity) sync_path(dir_ / "disparity");
}

// frames.jsonl's line of a frame whose images are (or will be) `name`.
static nlohmann::json frame_line(const Frame& frame, const std::string& name, bool disparity) {
  nlohmann::json line = {{"index", frame.index},
                         {"t", format_iso8601_utc(frame.t, 9)},
                         {"left", "left/" + name},
                         {"right", "right/" + name}};
  if (disparity) line["disparity"] = "disparity/" + name;
  if (frame.pan_deg) line["pan_deg"] = *frame.pan_deg;
  if (frame.tilt_deg) line["tilt_deg"] = *frame.tilt_deg;
  // Optional per-frame fields from live cameras (readers ignore unknown keys).
  if (frame.device_timestamp_ns) line["device_timestamp_ns"] = *frame.device_timestamp_ns;
  if (frame.exposure.exposure_us) line["exposure_us"] = *frame.exposure.exposure_us;
  if (frame.exposure.gain_db) line["gain_db"] = *frame.exposure.gain_db;
  return line;
}

void RecordingWriter::write(const Frame& frame) {
  const std::string index_file = (dir_ / "frames.jsonl").string();
  if (last_t_ && !(frame.t > *last_t_))
    throw InputError(index_file, static_cast<int>(count_ + 1), "t must strictly increase");
  if (frame.left.size() != cv::Size(rig_.camera.width, rig_.camera.height) ||
      frame.right.size() != frame.left.size())
    throw InputError(index_file, static_cast<int>(count_ + 1), "image size differs from the rig's");
  const std::string name = frame_name(count_);
  const bool disparity = !frame.disparity.empty() && rig_.disparity.has_value();
  const std::string line = frame_line(frame, name, disparity).dump() + "\n";
  if (pool_) {
    last_t_ = frame.t;
    ++count_;
    queue(frame, name, line, disparity);
    return;
  }
  write_image(dir_ / "left" / name, frame.left);
  write_image(dir_ / "right" / name, frame.right);
  if (disparity) write_image(dir_ / "disparity" / name, encode_disparity(frame.disparity, *rig_.disparity));
  // The images' renames reach the disk before the line that lists them.
  if (options_.synced) sync_image_dirs(disparity);
  append_line(line);
  last_t_ = frame.t;
  ++count_;
  ++listed_;
}

// Each image is a task of its own; the frame waits in order for its line.
void RecordingWriter::queue(const Frame& frame, const std::string& name, std::string line, bool disparity) {
  Queued q;
  q.line = std::move(line);
  q.disparity = disparity;
  for (const auto& [view, image] : {std::pair{"left", frame.left}, std::pair{"right", frame.right}})
    // An init-capture: a structured binding cannot be captured by name in
    // every compiler this builds with (clang 14).
    q.images.push_back(
        pool_->submit([this, path = dir_ / view / name, rgb = image] { write_image(path, rgb); }));
  if (q.disparity)
    q.images.push_back(pool_->submit([this, path = dir_ / "disparity" / name, d = frame.disparity] {
      write_image(path, encode_disparity(d, *rig_.disparity));
    }));
  queued_->push_back(std::move(q));
  list_done(false);
}

void RecordingWriter::flush() {
  if (queued_) list_done(true);
}

// Lists the leading queued frames whose images are synced (all of them, or
// while too many wait, waiting for them): one sync of each image directory,
// then their lines in one write. A frame whose image failed is left out and
// its error thrown once the frames before it are listed.
void RecordingWriter::list_done(bool all) {
  const std::size_t max_waiting = 2 * static_cast<std::size_t>(options_.threads) + 2;
  std::string lines;
  std::size_t n = 0;
  bool disparity = false;
  std::exception_ptr failed;
  while (!queued_->empty() && (all || queued_->size() > max_waiting || queued_->front().done())) {
    Queued& q = queued_->front();
    try {
      for (auto& f : q.images) f.get();
      lines += q.line;
      disparity |= q.disparity;
      ++n;
    } catch (...) {
      failed = std::current_exception();
    }
    queued_->pop_front();
    if (failed) break;
  }
  if (n > 0) {
    sync_image_dirs(disparity);
    append_line(lines);
    listed_ += n;
  }
  if (failed) std::rethrow_exception(failed);
}

}  // namespace probeless
