// One frame through every stage: linearise, geometry, sun, shadow, estimate.
// The daemon, `probeless replay`, `eval` and `bench` all run this same code.
#pragma once

#include "probeless/frame.hpp"
#include "probeless/geometry.hpp"
#include "probeless/illumination.hpp"
#include "probeless/rig.hpp"
#include "probeless/shadow_types.hpp"

#include <map>
#include <memory>
#include <string>

namespace probeless {

// Wall-clock milliseconds spent in each stage for the last frame; keys are
// stage names ("linearise", "disparity", "geometry", "vsky", "sun", "shadow",
// "samples", "estimate", "total").
using StageTimings = std::map<std::string, double>;

// What the pipeline hands to publishers for each frame.
struct FrameReport {
  Illumination illumination;
  StageTimings timings_ms;
  std::string warning;  // non-empty when the frame was degraded (e.g. bad input), said once per frame
};

struct PipelineConfig;  // pipeline_config.hpp

class Pipeline {
 public:
  Pipeline(const Rig& rig, const PipelineConfig& config);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  // Processes one frame. Never throws for bad frame content (NaN, wrong size,
  // missing images): such a frame yields a report whose illumination is the
  // last estimate marked stale, and a warning saying what was wrong.
  FrameReport process(const Frame& frame);

  // Applies a new configuration (SIGHUP): every knob can change live. Returns
  // what had to be reset for it ("" when nothing), e.g. the shadow history when
  // the lag changed. Throws std::invalid_argument for an invalid config (the old
  // one stays in force).
  std::string reconfigure(const PipelineConfig& config);

  const Rig& rig() const;

  // The last processed frame's intermediate results (for eval, debug images and
  // benchmarks). vsky is the cached static-scene sky view factor.
  const FrameGeometry& last_geometry() const;
  const ShadowFrameResult& last_shadows() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace probeless
