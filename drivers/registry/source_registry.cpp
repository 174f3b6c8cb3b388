#include "probeless/source_registry.hpp"

#include "encoder/encoder_listing.hpp"
#include "encoder/encoder_settings.hpp"
#include "probeless/error.hpp"
#include "replay/replay_kind.hpp"
#include "v4l2/v4l2_kind.hpp"
#ifdef PROBELESS_WITH_ARAVIS
#include "aravis/aravis_kind.hpp"
#endif

#include <sstream>

namespace probeless {
namespace {

std::vector<SourceKind> make_kinds() {
  std::vector<SourceKind> kinds{drivers::replay_source_kind(), drivers::v4l2_source_kind()};
#ifdef PROBELESS_WITH_ARAVIS
  kinds.push_back(drivers::aravis_source_kind());
#endif
  return kinds;
}

std::string no_encoders(const std::string& kind) {
  return "[source.encoders]: the " + kind +
         " source takes no encoders (a recording carries its frames' angles); remove the table, or set "
         "[source] kind to a camera";
}

}  // namespace

const std::vector<SourceKind>& built_in_source_kinds() {
  static const std::vector<SourceKind> kinds = make_kinds();
  return kinds;
}

std::string built_in_source_names() {
  std::string names;
  for (const SourceKind& k : built_in_source_kinds()) names += (names.empty() ? "" : ", ") + k.name;
  return names;
}

const SourceKind* find_source_kind(const std::string& name) {
  for (const SourceKind& k : built_in_source_kinds())
    if (k.name == name) return &k;
  return nullptr;
}

void check_source(const std::string& name, const toml::table& options, const std::string& file, int line) {
  const SourceKind* kind = find_source_kind(name);
  if (!kind)
    throw InputError(file, line,
                     "[source] kind: \"" + name + "\" is not built into this program (built-in kinds: " +
                         built_in_source_names() + ")");
  kind->check(options, file);
}

void check_encoders(const std::string& kind, const toml::table& encoders, const std::string& file) {
  const SourceKind* k = find_source_kind(kind);
  if (k && !k->takes_encoders) {
    // A table made only by [source.encoders.pan] has no line of its own: its first axis's.
    auto line = encoders.source().begin.line;
    for (const auto& [key, node] : encoders)
      if (line == 0) line = node.source().begin.line;
    throw InputError(file, static_cast<int>(line), no_encoders(kind));
  }
  drivers::parse_encoder_settings(encoders, file);
}

std::unique_ptr<FrameSource> make_source(const SourceSpec& spec, const std::string& file, SourceLogFn log) {
  check_source(spec.kind, spec.options, file, 0);
  const SourceKind& kind = *find_source_kind(spec.kind);
  if (spec.encoders.empty()) return kind.make(spec, file, std::move(log));
  // Before the source opens: the kind (a command-line --replay) may have replaced the file's.
  if (!kind.takes_encoders) throw std::invalid_argument(file + ": " + no_encoders(spec.kind));
  const drivers::EncoderSettings encoders = drivers::parse_encoder_settings(spec.encoders, file);
  std::unique_ptr<FrameSource> source = kind.make(spec, file, log);
  auto* device = dynamic_cast<DeviceSource*>(source.get());
  if (!device)
    throw std::invalid_argument(file + ": [source.encoders]: the " + spec.kind +
                                " source cannot take the encoders' angles");
  device->attach_angles(drivers::open_encoders(encoders, std::move(log)));
  return source;
}

std::string list_sources(const toml::table& encoders, const std::string& file) {
  std::ostringstream out;
  for (const SourceKind& k : built_in_source_kinds()) {
    out << k.name << ": " << k.summary << "\n";
    const std::vector<std::string> devices = k.devices();
    if (devices.empty()) out << "  (no devices found)\n";
    for (const std::string& d : devices) out << "  " << d << "\n";
  }
  out << drivers::list_encoders(encoders, file);
  return out.str();
}

}  // namespace probeless
