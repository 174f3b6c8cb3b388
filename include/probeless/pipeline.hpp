// One frame through every stage: linearise, geometry, sun, shadow, estimate.
// The daemon, `probeless replay`, `eval` and `bench` all run this same code.
#pragma once

#include "probeless/frame.hpp"
#include "probeless/illumination.hpp"
#include "probeless/rig.hpp"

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

  // Applies a new configuration (SIGHUP). Keys that cannot change live are
  // listed in the returned string ("" when all applied).
  std::string reconfigure(const PipelineConfig& config);

  const Rig& rig() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace probeless
