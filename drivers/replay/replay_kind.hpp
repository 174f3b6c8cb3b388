// The "replay" entry of the source registry: [source] path, rate, max_rate, loop.
#pragma once

#include "probeless/source_registry.hpp"

namespace probeless::drivers {

SourceKind replay_source_kind();

}  // namespace probeless::drivers
