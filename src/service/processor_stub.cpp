// Built when the pipeline library is not part of this build.
#include "processor.hpp"

#include <spdlog/spdlog.h>

namespace probeless::service {

void check_pipeline_config(const ServiceConfig& config) {
  if (config.root.contains("pipeline"))
    spdlog::warn("{}: [pipeline] is not checked: this probelessd is built without the pipeline", config.file);
}

Processor make_processor(const Rig&, const ServiceConfig&, bool) {
  Processor p;
  p.description = "pass-through (this probelessd is built without the pipeline)";
  p.process = [](const Frame& f) { return passthrough_report(f, "estimation not built in"); };
  p.reconfigure = [](const ServiceConfig&) { return std::string(); };
  return p;
}

}  // namespace probeless::service
