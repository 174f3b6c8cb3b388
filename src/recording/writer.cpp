// RecordingWriter: writes recording-v1 incrementally, so a stopped recorder
// leaves a valid recording of every frame written so far.
#include "probeless/recording.hpp"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>

namespace probeless {

namespace fs = std::filesystem;

namespace {

std::string frame_name(std::size_t n) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06zu.png", n);
  return buf;
}

void write_png(const fs::path& path, const cv::Mat& img) {
  if (!cv::imwrite(path.string(), img)) throw InputError(path.string(), 0, "cannot write image");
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

RecordingWriter::RecordingWriter(fs::path dir, const Rig& rig) : dir_(std::move(dir)), rig_(rig) {
  fs::create_directories(dir_ / "left");
  fs::create_directories(dir_ / "right");
  if (rig_.disparity) fs::create_directories(dir_ / "disparity");
  {
    std::ofstream out(dir_ / "recording.json", std::ios::trunc);
    out << rig_to_json(rig_);
    if (!out) throw InputError((dir_ / "recording.json").string(), 0, "cannot write");
  }
  std::ofstream(dir_ / "frames.jsonl", std::ios::trunc);
}

void RecordingWriter::write(const Frame& frame) {
  const std::string index_file = (dir_ / "frames.jsonl").string();
  if (last_t_ && !(frame.t > *last_t_))
    throw InputError(index_file, static_cast<int>(count_ + 1), "t must strictly increase");
  if (frame.left.size() != cv::Size(rig_.camera.width, rig_.camera.height) ||
      frame.right.size() != frame.left.size())
    throw InputError(index_file, static_cast<int>(count_ + 1), "image size differs from the rig's");
  const std::string name = frame_name(count_);
  cv::Mat bgr;
  cv::cvtColor(frame.left, bgr, cv::COLOR_RGB2BGR);
  write_png(dir_ / "left" / name, bgr);
  cv::cvtColor(frame.right, bgr, cv::COLOR_RGB2BGR);
  write_png(dir_ / "right" / name, bgr);

  nlohmann::json line = {{"index", frame.index},
                         {"t", format_iso8601_utc(frame.t, 9)},
                         {"left", "left/" + name},
                         {"right", "right/" + name}};
  if (!frame.disparity.empty() && rig_.disparity) {
    write_png(dir_ / "disparity" / name, encode_disparity(frame.disparity, *rig_.disparity));
    line["disparity"] = "disparity/" + name;
  }
  if (frame.pan_deg) line["pan_deg"] = *frame.pan_deg;
  if (frame.tilt_deg) line["tilt_deg"] = *frame.tilt_deg;
  std::ofstream out(index_file, std::ios::app);
  out << line.dump() << "\n";
  out.flush();
  if (!out) throw InputError(index_file, static_cast<int>(count_ + 1), "cannot append");
  last_t_ = frame.t;
  ++count_;
}

}  // namespace probeless
