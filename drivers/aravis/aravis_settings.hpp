// [source.aravis]: which cameras, how their frames hold the two views, and
// the camera settings (every key is described in config/probeless.toml).
#pragma once

#include "aravis/aravis_device.hpp"
#include "probeless/frame_source.hpp"

#include <toml++/toml.h>

#include <string>
#include <vector>

namespace probeless::drivers {

enum class StereoLayout {
  SideBySide,  // one camera, left view in the left half of each image, right in the right half
  MultiPart,   // one camera, GenICam multi-part payload: left, right[, disparity]
  Pair,        // two cameras (left, right), frames paired by device timestamp
};

struct AravisSettings {
  std::string rig_file;  // recording.json (recording-v1) describing the rig
  std::vector<AravisDeviceConfig> devices;
  StereoLayout layout = StereoLayout::SideBySide;
  std::int64_t pair_tolerance_ns = 1'000'000;
  bool fake_interface = false;  // enable Aravis' in-process fake camera ("Fake_1")
  ReconnectPolicy reconnect;
};

// Throws InputError naming file, line and key.
AravisSettings parse_aravis_settings(const toml::table& table, const std::string& file);

}  // namespace probeless::drivers
