// RecordingReader: validates the whole index on open, loads images on demand.
#include "probeless/recording.hpp"
#include "recording/json_util.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <fstream>
#include <sstream>

namespace probeless {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string read_text_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, "cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path.string(), 0, "read error");
  return ss.str();
}

std::optional<double> optional_number(const json& obj, const std::string& key, const JsonContext& ctx) {
  if (!obj.contains(key) || obj[key].is_null()) return std::nullopt;
  return require_number(obj, key, ctx);
}

// A relative path inside the recording: no absolute paths, no "..", so a
// recording cannot make the reader open files outside its directory.
std::string require_relative_path(const json& obj, const std::string& key, const JsonContext& ctx) {
  const std::string p = require_string(obj, key, ctx);
  const fs::path path(p);
  if (p.empty() || path.is_absolute()) ctx.fail(key + ": must be a relative path inside the recording");
  for (const auto& part : path)
    if (part == "..") ctx.fail(key + ": must not contain \"..\"");
  return p;
}

FrameEntry parse_entry(const std::string& line_text, const std::string& file, int line) {
  const JsonContext ctx{file, line, ""};
  const json obj = parse_json_text(line_text, file, line);
  if (!obj.is_object()) ctx.fail("expected one JSON object per line");
  FrameEntry e;
  e.line = line;
  if (!obj.contains("index") || !obj["index"].is_number_integer())
    ctx.fail("index: missing or not an integer");
  e.index = obj["index"].get<std::int64_t>();
  const std::string t = require_string(obj, "t", ctx);
  const auto parsed = parse_iso8601_utc(t);
  if (!parsed) ctx.fail("t: \"" + t + "\" is not an ISO 8601 UTC time like 2009-05-12T11:30:00.000Z");
  e.t = *parsed;
  e.left = require_relative_path(obj, "left", ctx);
  e.right = require_relative_path(obj, "right", ctx);
  if (obj.contains("disparity") && !obj["disparity"].is_null())
    e.disparity = require_relative_path(obj, "disparity", ctx);
  e.pan_deg = optional_number(obj, "pan_deg", ctx);
  e.tilt_deg = optional_number(obj, "tilt_deg", ctx);
  return e;
}

// `colour_required`: the left image feeds the shadow stage's chromaticity test,
// which a grey image would pass for every pixel; the right one only feeds
// stereo matching and may be grey.
cv::Mat read_colour(const fs::path& path, const std::string& index_file, int line,
                    const CameraIntrinsics& cam, bool colour_required) {
  if (!fs::exists(path)) throw InputError(index_file, line, "image " + path.string() + " does not exist");
  cv::Mat img = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (img.empty())
    throw InputError(
        path.string(), 0,
        "unreadable or corrupt image (referenced from " + index_file + ":" + std::to_string(line) + ")");
  if (img.depth() != CV_8U && img.depth() != CV_16U)
    throw InputError(path.string(), 0, "expected an 8- or 16-bit image");
  if (img.channels() == 4)
    cv::cvtColor(img, img, cv::COLOR_BGRA2RGB);
  else if (img.channels() == 3)
    cv::cvtColor(img, img, cv::COLOR_BGR2RGB);
  else if (img.channels() == 1 && colour_required)
    throw InputError(
        path.string(), 0,
        "the left image is greyscale; the shadow test needs colour (only the right image may be grey)");
  else if (img.channels() == 1)
    cv::cvtColor(img, img, cv::COLOR_GRAY2RGB);
  else
    throw InputError(path.string(), 0, "unsupported channel count " + std::to_string(img.channels()));
  if (img.cols != cam.width || img.rows != cam.height)
    throw InputError(path.string(), 0,
                     "image is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                         ", recording.json says " + std::to_string(cam.width) + "x" +
                         std::to_string(cam.height));
  return img;
}

cv::Mat read_disparity(const fs::path& path, const std::string& index_file, int line, const Rig& rig) {
  if (!rig.disparity)
    throw InputError(index_file, line,
                     "frame has a disparity image but recording.json has no \"disparity\" encoding");
  if (!fs::exists(path))
    throw InputError(index_file, line, "disparity image " + path.string() + " does not exist");
  cv::Mat raw = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (raw.empty()) throw InputError(path.string(), 0, "unreadable or corrupt disparity image");
  if (raw.channels() != 1 || raw.depth() != CV_16U)
    throw InputError(path.string(), 0, "disparity must be a 16-bit single-channel PNG");
  if (raw.cols != rig.camera.width || raw.rows != rig.camera.height)
    throw InputError(path.string(), 0, "disparity size differs from the camera's");
  cv::Mat disp(raw.size(), CV_32FC1);
  const auto invalid = static_cast<std::uint16_t>(rig.disparity->invalid);
  const float inv_scale = static_cast<float>(1.0 / rig.disparity->scale);
  for (int y = 0; y < raw.rows; ++y) {
    const auto* in = raw.ptr<std::uint16_t>(y);
    auto* out = disp.ptr<float>(y);
    for (int x = 0; x < raw.cols; ++x)
      out[x] = in[x] == invalid ? NAN : static_cast<float>(in[x]) * inv_scale;
  }
  return disp;
}

}  // namespace

RecordingReader::RecordingReader(fs::path dir) : dir_(std::move(dir)) {
  if (!fs::is_directory(dir_)) throw InputError(dir_.string(), 0, "not a recording directory");
  const fs::path rig_path = dir_ / "recording.json";
  if (!fs::exists(rig_path))
    throw InputError(rig_path.string(), 0, "missing (every recording has recording.json)");
  rig_ = parse_rig_json(read_text_file(rig_path), rig_path.string());

  const fs::path frames_path = dir_ / "frames.jsonl";
  if (!fs::exists(frames_path))
    throw InputError(frames_path.string(), 0, "missing (every recording has frames.jsonl)");
  std::istringstream lines(read_text_file(frames_path));
  std::string text;
  int line = 0;
  const std::string file = frames_path.string();
  while (std::getline(lines, text)) {
    ++line;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (text.find_first_not_of(" \t") == std::string::npos) continue;  // blank lines carry nothing
    FrameEntry e = parse_entry(text, file, line);
    if (!entries_.empty() && !(e.t > entries_.back().t))
      throw InputError(file, line,
                       "t: " + format_iso8601_utc(e.t) + " is not after the previous frame's " +
                           format_iso8601_utc(entries_.back().t) + " (times must strictly increase)");
    if (e.disparity && !rig_.disparity)
      throw InputError(file, line, "disparity given but recording.json has no \"disparity\" encoding");
    entries_.push_back(std::move(e));
  }
  if (entries_.empty()) throw InputError(file, 0, "no frames");
}

Frame RecordingReader::load(std::size_t i) const {
  if (i >= entries_.size())
    throw std::out_of_range("RecordingReader::load: frame " + std::to_string(i) + " out of range");
  const FrameEntry& e = entries_[i];
  const std::string index_file = (dir_ / "frames.jsonl").string();
  Frame f;
  f.index = e.index;
  f.t = e.t;
  f.pan_deg = e.pan_deg;
  f.tilt_deg = e.tilt_deg;
  f.left = read_colour(dir_ / e.left, index_file, e.line, rig_.camera, true);
  f.right = read_colour(dir_ / e.right, index_file, e.line, rig_.camera, false);
  if (f.left.depth() != f.right.depth())
    throw InputError(index_file, e.line, "left and right images differ in bit depth");
  if (e.disparity) f.disparity = read_disparity(dir_ / *e.disparity, index_file, e.line, rig_);
  return f;
}

}  // namespace probeless
