// RecordingReader: validates the whole index on open, loads images on demand.
#include "probeless/recording.hpp"
#include "recording/frame_image.hpp"

#include <fstream>
#include <sstream>

namespace probeless {

namespace fs = std::filesystem;
namespace {

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, "cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path.string(), 0, "read error");
  return ss.str();
}

// The bytes of an image file; a missing file is an error at the frames.jsonl line naming it.
std::string read_image_file(const fs::path& path, const std::string& what, const std::string& index_file,
                            int line) {
  if (!fs::exists(path)) throw InputError(index_file, line, what + " " + path.string() + " does not exist");
  return read_file(path);
}

}  // namespace

RecordingReader::RecordingReader(fs::path dir) : dir_(std::move(dir)) {
  if (!fs::is_directory(dir_)) throw InputError(dir_.string(), 0, "not a recording directory");
  const fs::path rig_path = dir_ / "recording.json";
  if (!fs::exists(rig_path))
    throw InputError(rig_path.string(), 0, "missing (every recording has recording.json)");
  rig_ = parse_rig_json(read_file(rig_path), rig_path.string());

  const fs::path frames_path = dir_ / "frames.jsonl";
  if (!fs::exists(frames_path))
    throw InputError(frames_path.string(), 0, "missing (every recording has frames.jsonl)");
  std::istringstream lines(read_file(frames_path));
  std::string text;
  int line = 0;
  const std::string file = frames_path.string();
  while (std::getline(lines, text)) {
    ++line;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (text.find_first_not_of(" \t") == std::string::npos) continue;  // blank lines carry nothing
    FrameEntry e = parse_frame_entry(text, file, line);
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
  f.exposure.exposure_us = e.exposure_us;
  f.exposure.gain_db = e.gain_db;
  f.tilt_deg = e.tilt_deg;
  const ImageOrigin left{(dir_ / e.left).string(), index_file + ":" + std::to_string(e.line)};
  const ImageOrigin right{(dir_ / e.right).string(), left.referenced_from};
  f.left = decode_colour_image(read_image_file(left.file, "image", index_file, e.line), rig_.camera, left,
                               ColourNeed::Required);
  f.right = decode_colour_image(read_image_file(right.file, "image", index_file, e.line), rig_.camera, right);
  if (f.left.depth() != f.right.depth())
    throw InputError(index_file, e.line, "left and right images differ in bit depth");
  if (e.disparity) {
    if (!rig_.disparity)
      throw InputError(index_file, e.line,
                       "frame has a disparity image but recording.json has no \"disparity\" encoding");
    const ImageOrigin disparity{(dir_ / *e.disparity).string(), left.referenced_from};
    f.disparity =
        decode_disparity_image(read_image_file(disparity.file, "disparity image", index_file, e.line),
                               rig_.camera, *rig_.disparity, disparity);
  }
  return f;
}

}  // namespace probeless
