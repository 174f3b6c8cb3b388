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

// What the pipeline keeps of a frame for renderers (PipelineConfig::keep_scene):
// the image and the static scene's geometry (scene_model.hpp builds the mesh).
struct SceneSnapshot {
  std::int64_t frame_index = -1;
  cv::Mat left_encoded;   // the left image as captured (RGB, 8- or 16-bit)
  cv::Mat linear_rgb;     // CV_32FC3, camera units
  cv::Mat depth;          // CV_32FC1, the static scene's depth (metres, camera z)
  cv::Mat normals_world;  // CV_32FC3, its unit ENU normals
  cv::Mat vsky;           // CV_32FC1, its sky view factor
  CameraIntrinsics camera;
  Pose pose;
};

// What the pipeline hands to publishers for each frame.
struct FrameReport {
  Illumination illumination;
  StageTimings timings_ms;
  std::string warning;  // non-empty when the frame was degraded (e.g. bad input), said once per frame
  std::shared_ptr<const SceneSnapshot> scene;  // with PipelineConfig::keep_scene, else null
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
