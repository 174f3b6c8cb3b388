// One line of frames.jsonl -> FrameEntry.
#include "probeless/recording.hpp"
#include "probeless/time.hpp"
#include "recording/json_util.hpp"

#include <filesystem>

namespace probeless {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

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

}  // namespace

FrameEntry parse_frame_entry(const std::string& line_text, const std::string& file, int line) {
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
  e.exposure_us = optional_number(obj, "exposure_us", ctx);
  if (e.exposure_us && !(*e.exposure_us > 0)) ctx.fail("exposure_us: must be > 0");
  e.gain_db = optional_number(obj, "gain_db", ctx);
  return e;
}

}  // namespace probeless
