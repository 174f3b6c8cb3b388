// The "aravis" entry of the source registry: [source.aravis].
#pragma once

#include "probeless/source_registry.hpp"

namespace probeless::drivers {

SourceKind aravis_source_kind();

}  // namespace probeless::drivers
