#pragma once

#include "probeless/recording.hpp"

#include <string>

namespace probeless::drivers {

// The rig (both cameras' calibration) a camera back end reads from the JSON
// file its settings name. `setting` names that setting in the error, e.g.
// "[source.v4l2] rig": a missing file is the user's config, not the camera.
Rig load_rig_file(const std::string& path, const std::string& setting);

}  // namespace probeless::drivers
