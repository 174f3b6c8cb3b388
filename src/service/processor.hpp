// What probelessd runs per frame: the Pipeline, or with --no-estimate a
// pass-through that publishes frames without an estimate, which is what
// transport tests and client development need.
#pragma once

#include "probeless/rig.hpp"
#include "probeless/service.hpp"
#include "probeless/service_config.hpp"

#include <functional>
#include <memory>
#include <string>

namespace probeless::service {

struct Processor {
  StagedProcessFn process;
  int threads = 1;  // frames in flight ([pipeline] threads)
  // Applies the pipeline knobs of a reloaded config; call it in the processing
  // step (Service::run_between_frames). Returns the keys that need a restart ("" = all applied).
  std::function<std::string(const ServiceConfig&)> reconfigure;
  std::string description;
};

// `rig` with the config's [site] values (parsed and checked when the file was
// loaded) in place of its site.
Rig apply_site(Rig rig, const ServiceConfig& config);

// Throws InputError (file, line, key) when the config's [pipeline] tables are invalid.
void check_pipeline_config(const ServiceConfig& config);

// `rig` comes from the source; [site] values in the config replace its site.
Processor make_processor(const Rig& rig, const ServiceConfig& config, bool estimate);

// The pass-through: an invalid Illumination carrying the frame's index and time.
FrameReport passthrough_report(const Frame& frame, const std::string& reason);

}  // namespace probeless::service
