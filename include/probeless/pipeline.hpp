// One frame through every stage: linearise, geometry, sun, shadow, estimate.
// The daemon, `probeless replay`, `eval` and `bench` all run this same code,
// through run_frames() (pipeline_runner.hpp), which overlaps frames.
#pragma once

#include "probeless/frame.hpp"
#include "probeless/geometry.hpp"
#include "probeless/illumination.hpp"
#include "probeless/rig.hpp"
#include "probeless/shadow_types.hpp"

#include <cstdint>
#include <map>
#include <memory>
#include <string>

namespace probeless {

// Wall-clock milliseconds spent in each stage of one frame; keys are stage
// names: those of Pipeline::prepare ("linearise", "disparity", "geometry",
// "sun", "exposure", "gather"), those of Pipeline::finish ("vsky", "range",
// "shadow", "samples", "estimate"), and "total", the frame's prepare plus finish (its
// CPU time on one core; frames overlap, so throughput is not 1000 / total).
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

// Sets the process's glibc allocator for frames in flight (a fixed mmap
// threshold, two arenas) so freed frame maps go back to the system; a policy
// of the whole process, so the programs call it once at start, not the
// library. A no-op elsewhere than glibc.
void bound_heap_growth();

struct PipelineConfig;  // pipeline_config.hpp
struct PreparedFrame;   // the frame-local results of Pipeline::prepare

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

  // process() in two steps. prepare() does the work that needs only the frame
  // (linearise, disparity, depth, normals, sun, gather maps): it is
  // thread-safe, and runs for later frames while finish() runs for an earlier
  // one. finish() does the rest, which carries state from frame to frame
  // (static depth, search range, V_sky cache, shadow differencing, samples,
  // estimate): call it once per prepared frame, one at a time, in the order
  // of `sequence`. A frame prepared before a reconfigure() keeps the knobs it
  // was prepared with.
  //
  // `sequence` counts the frames handed to this pipeline before this one
  // (from frames_finished() when none is in flight). The frame searches the
  // disparity range the scene needed after frame sequence - 2 finished:
  // prepare() waits for that finish, which has always happened with up to two
  // frames in flight.
  std::shared_ptr<PreparedFrame> prepare(const Frame& frame, std::uint64_t sequence) const;
  FrameReport finish(PreparedFrame& prepared);
  std::uint64_t frames_finished() const;

  // Applies a new configuration (SIGHUP): every knob can change live. Returns
  // what had to be reset for it ("" when nothing), e.g. the shadow history when
  // the lag changed. Throws std::invalid_argument for an invalid config (the old
  // one stays in force).
  std::string reconfigure(const PipelineConfig& config);

  const Rig& rig() const;
  // PipelineConfig::threads: how many frames run_frames() keeps in flight.
  int threads() const;

  // The last processed frame's intermediate results (for eval, debug images and
  // benchmarks). vsky is the cached static-scene sky view factor.
  const FrameGeometry& last_geometry() const;
  const ShadowFrameResult& last_shadows() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace probeless
