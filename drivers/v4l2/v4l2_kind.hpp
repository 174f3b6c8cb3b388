// The "v4l2" entry of the source registry: [source.v4l2].
#pragma once

#include "probeless/source_registry.hpp"

namespace probeless::drivers {

SourceKind v4l2_source_kind();

}  // namespace probeless::drivers
