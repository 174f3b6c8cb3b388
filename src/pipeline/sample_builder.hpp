// Internal: verified shadow pixels + geometry -> the estimator's ShadowSamples.
#pragma once

#include "pipeline/gather_maps.hpp"
#include "pipeline/occluder_radiance.hpp"
#include "pipeline/static_depth.hpp"
#include "probeless/geometry.hpp"
#include "probeless/illumination.hpp"
#include "probeless/shadow_types.hpp"

#include <vector>

namespace probeless {

struct SampleBuilderConfig {
  int max_samples = 4000;  // vote subsampling: a deterministic stride over the observations
  bool indirect = true;    // gather indirect light (else only V_sky)
  VskyConfig gather;       // hemisphere directions and march
  // Full-resolution pixels at each end of a row of the moving object taken for
  // stereo matches spilled onto the background beside it: half the default
  // 5-px matching window, whose matches straddle the silhouette. The spill
  // that matches the shadow's own light is wider on `probeless synth`'s
  // untextured walker (4 px) and narrower on the path-traced ones (0-2 px;
  // docs/estimator.md, "Model selection").
  float moving_spill_px = 2.0f;
  // A moving-mask pixel is on the object where its depth is nearer than the
  // lit frame's by this fraction: the static depth model's own tolerance for
  // "changed", so the object is what that model calls not static.
  float object_nearer_rel = StaticDepthConfig{}.tolerance_rel;
  // The shadowed frame's gather takes the moving object's unsunlit radiance
  // (unsunlit_radiance, under build_samples' OccluderLight) for its image's
  // on all of the object's pixels (moving_object_extent without the spill
  // left out): a shadow sees the side of its occluder away from the sun.
  // Off by default: alone it moves k both ways over the public scenes
  // (docs/estimator.md, "Wet-glossy-square's gathered G").
  bool occluder_unsunlit = false;
};

// The moving object's depth extent per pixel of `now` (CV_32FC1 of its size,
// metres; 0 off the object), for the sky it hides from its shadow. Its
// pixels: `moving` (the shadow stage's depth-change mask, full resolution,
// resampled to the map) where `now`'s depth is nearer than `lit`'s (the
// object's place now, not the one it left), nearer by more than nearer_rel of
// the lit depth. A person is about as deep as it
// is wide: each row's run of object pixels is taken for the section of a
// round body of that width, 2 sqrt(r^2 - x^2) deep at x from its middle
// (r = half the run's width at its median depth), where the depth map alone
// would make it a wall of its outline as deep as the march's thickness.
// spill_px full-resolution pixels at each end of a run are left out (the
// stereo silhouette's spill); a run no wider than twice that is dropped.
cv::Mat moving_object_extent(const cv::Mat& moving, const GatherMaps& now, const GatherMaps* lit,
                             float spill_px, float nearer_rel);
// The same into `out`, with `mask` for the resampled moving mask: both keep
// their buffers when they already have the map's size and type.
const cv::Mat& moving_object_extent(const cv::Mat& moving, const GatherMaps& now, const GatherMaps* lit,
                                    float spill_px, float nearer_rel, cv::Mat& out, cv::Mat& mask);

// Map-sized buffers build_samples keeps from one frame to the next: made
// afresh each frame, they cost a page fault per 4 kB (maps of 0.3-1 MB are
// mapped and unmapped by the allocator, bound_heap_growth).
struct SampleScratch {
  cv::Mat mask;            // the moving mask at the maps' size
  cv::Mat extent, object;  // moving_object_extent with and without the spill
  cv::Mat unsunlit;        // unsunlit_radiance's
};

// Builds one sample per (subsampled) observation with a finite normal. V_sky,
// the sky moment and the indirect light come from a hemisphere gather in `now`
// (the shadowed frame, moving object included) and in `lit` (the reference
// frame; when null, the shadowed frame's values stand in for it). With the
// shadow stage's moving mask, each sample's hidden_sky is the sky the moving
// object hides in `now` (moving_object_extent), and the indirect light the
// shadowed frame gathers on the object is its radiance towards the shadow
// under `light` (unsunlit_radiance; the image's own without an active light).
// `scratch` (may be null) lends the buffers of the maps made on the way.
std::vector<ShadowSample> build_samples(const ShadowFrameResult& shadows, const cv::Mat& normals_world,
                                        const GatherMaps& now, const GatherMaps* lit,
                                        const SampleBuilderConfig& config, const OccluderLight& light = {},
                                        SampleScratch* scratch = nullptr);

}  // namespace probeless
