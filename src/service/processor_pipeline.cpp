// probelessd's per-frame processing: the Pipeline.
#include "probeless/pipeline.hpp"

#include "probeless/pipeline_config.hpp"
#include "probeless/site.hpp"
#include "processor.hpp"

#include <spdlog/spdlog.h>

#include <sstream>

namespace probeless::service {
namespace {

PipelineConfig pipeline_config(const ServiceConfig& config) {
  PipelineConfig pc = parse_pipeline_config(config.root, config.file.empty() ? "(defaults)" : config.file);
  if (config.site.magnetic_declination_deg) pc.north_offset_deg = *config.site.magnetic_declination_deg;
  pc.keep_scene = config.http.enabled;  // the HTTP endpoint serves the frame and the scene
  try {
    validate(pc);
  } catch (const std::invalid_argument& e) {
    throw InputError(config.file, 0, std::string("[pipeline] ") + e.what());
  }
  return pc;
}

}  // namespace

Rig apply_site(Rig rig, const ServiceConfig& config) {
  const SiteSection& site = config.site;
  if (site.position) {
    rig.site.latitude_deg = site.position->latitude_deg;
    rig.site.longitude_deg = site.position->longitude_deg;
  }
  if (site.height_m) rig.site.height_m = *site.height_m;
  return rig;
}

void check_pipeline_config(const ServiceConfig& config) { (void)pipeline_config(config); }

Processor make_processor(const Rig& rig, const ServiceConfig& config, bool estimate) {
  Processor p;
  if (!estimate) {
    p.description = "pass-through (--no-estimate)";
    p.process = [](const Frame& f, std::uint64_t) -> std::function<FrameReport()> {
      return [f] { return passthrough_report(f, "estimation disabled (--no-estimate)"); };
    };
    p.reconfigure = [](const ServiceConfig&) { return std::string(); };
    return p;
  }
  auto pipeline = std::make_shared<Pipeline>(apply_site(rig, config), pipeline_config(config));
  p.description = "pipeline (preset " + pipeline_config(config).preset + ")";
  p.threads = pipeline->threads();
  p.process = [pipeline](const Frame& f, std::uint64_t sequence) -> std::function<FrameReport()> {
    std::shared_ptr<PreparedFrame> prepared = pipeline->prepare(f, sequence);
    return [pipeline, prepared] { return pipeline->finish(*prepared); };
  };
  p.reconfigure = [pipeline](const ServiceConfig& c) { return pipeline->reconfigure(pipeline_config(c)); };
  return p;
}

}  // namespace probeless::service
