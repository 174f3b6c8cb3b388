// The built-in frame source back ends, by the [source] kind that selects them.
//
// [source] holds what every kind shares (kind; replay's path, rate, max_rate,
// loop); each back end reads its own table, [source.<kind>], and nothing else
// in the program knows a back end's name or type.
#pragma once

#include "probeless/frame_source.hpp"

#include <toml++/toml.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace probeless {

struct SourceSpec {
  std::string kind = "replay";  // one of built_in_source_kinds()
  std::string path;             // replay: the recording directory
  double rate = 1.0;            // replay speed factor
  bool max_rate = false;        // replay as fast as the pipeline goes (never drops)
  bool loop = false;            // replay: start over at the end
  toml::table options;          // [source.<kind>] (empty when absent)
  toml::table encoders;         // [source.encoders]: pan/tilt for a live source's frames (empty when absent)

  // A replay of `recording` instead of the configured source (--replay): a
  // camera's own [source.<kind>] table goes with it; [source.encoders] stays,
  // for the check to refuse (a recording's frames carry their angles).
  void replay_instead(const std::string& recording) {
    if (kind != "replay") options = toml::table{};
    kind = "replay";
    path = recording;
  }
};

struct SourceKind {
  std::string name;
  std::string summary;  // one line: what it captures from
  // Validates [source.<kind>]; throws InputError naming `file`, the line and the key.
  std::function<void(const toml::table& options, const std::string& file)> check;
  std::function<std::unique_ptr<FrameSource>(const SourceSpec& spec, const std::string& file,
                                             SourceLogFn log)>
      make;
  // The devices this back end finds now, one line each ("" when it has none to find).
  std::function<std::vector<std::string>()> devices;
  // Whether [source.encoders] applies: a live camera's frames take their
  // angles from encoders; a recording's frames carry the angles they had.
  bool takes_encoders = true;
};

const std::vector<SourceKind>& built_in_source_kinds();
// "replay, aravis, ..."
std::string built_in_source_names();
// nullptr when `name` is not built in.
const SourceKind* find_source_kind(const std::string& name);

// Checks kind and its [source.<kind>] table `options`: InputError (at `line`
// for an unknown kind). Pass the table as parsed from the file: a copy of a
// TOML table (such as SourceSpec::options) no longer knows its lines.
void check_source(const std::string& kind, const toml::table& options, const std::string& file, int line);
// Checks [source.encoders] (the table as parsed) for the source `kind`:
// InputError naming the line and key, or the table and the source when that
// kind takes no encoders. An unknown kind is left to check_source.
void check_encoders(const std::string& kind, const toml::table& encoders, const std::string& file);
// Opens the configured source (and its encoders, whose angles its frames then carry); throws with a message
// naming what is wrong: std::invalid_argument when the configuration lacks what the kind needs or holds a bad
// value (probelessd exits 78), anything else when the source cannot be opened (exit 66).
std::unique_ptr<FrameSource> make_source(const SourceSpec& spec, const std::string& file, SourceLogFn log);
// probelessd --list-sources: every back end and the devices it finds, then
// the encoder back ends: the GPIO chips, and where the USB counter devices
// that `encoders` ([source.encoders], empty without a config) names are.
std::string list_sources(const toml::table& encoders = {}, const std::string& file = "");

}  // namespace probeless
