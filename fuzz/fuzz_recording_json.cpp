// recording.json text through parse_rig_json, as RecordingReader reads it.
// Bad input must end in an InputError naming the file; any other exception
// escapes and is reported as a crash.
#include "probeless/recording.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const probeless::Rig rig = probeless::parse_rig_json(text, "recording.json");
    // What the reader promises to the pipeline about an accepted rig.
    const auto& c = rig.camera;
    if (c.width <= 0 || c.height <= 0 || !(c.fx > 0) || !(c.fy > 0) || !(c.baseline_m > 0) ||
        !std::isfinite(c.cx) || !std::isfinite(c.cy))
      __builtin_trap();
  } catch (const probeless::InputError& e) {
    if (e.file() != "recording.json") __builtin_trap();
  }
  return 0;
}
