// The ray tracer: one ray per pixel centre, a point sun with shadow rays, and
// the sky view factor by cosine-weighted hemisphere samples (sky_sampling.hpp).
// No interreflection, so every pixel follows the estimator's model exactly:
//   L = albedo * (E_sun_perp * max(0, n.s) * lit + pi * L_sky * V_sky) / pi.
//
// The static scene (ground, boxes) is traced once per view and pose
// (StaticView, with V_sky from sky_samples directions); each frame then adds
// the walker: pixels that see it are shaded from scratch, the others only test
// their sun ray against it and subtract the sky it hides (occluder_sky_samples
// directions, culled by the walker's bounding cone).
#pragma once

#include "synth/camera.hpp"
#include "synth/scene.hpp"
#include "synth/sky_sampling.hpp"
#include "synth/sky_shape.hpp"
#include "synth/sun_setup.hpp"

#include <opencv2/core.hpp>

#include <optional>
#include <vector>

namespace probeless::synth {

struct Lighting {
  bool sun_present = true;  // false: no direct light, every surface is in "sun shadow"
  cv::Vec3d sun_direction{0, 0, 1};
  cv::Vec3d E_sun_perp{0, 0, 0};  // 0 when the sun is absent
  cv::Vec3d L_sky{0, 0, 0};
  SkyShape sky;               // L(d) = L_sky f(d); uniform by default
  double sky_horizontal = 1;  // sky.horizontal_factor(), computed once
};

// Everything about one view that does not change while the walker moves.
struct StaticPixel {
  cv::Vec3d point;
  cv::Vec3d normal;
  cv::Vec3f albedo;
  double t = 0;          // ray distance
  float vsky = 0;        // cosine-weighted sky view factor (the sky's shape not included)
  float sky_factor = 0;  // the same weighted by the sky's shape: E_sky = pi L_sky sky_factor
  int id = kIdSky;
  int wet = -1;      // index into Scene::wet, -1 = none
  bool lit = false;  // n.s > 0 and the sun ray is free of static objects
  // One bounce of interreflection: irradiance from the static surfaces the
  // point sees (RenderOptions::indirect_samples), renderer units.
  cv::Vec3f indirect{0, 0, 0};
};

struct StaticView {
  ViewCamera camera;
  int view = 0;
  std::vector<StaticPixel> pixels;  // row-major, width*height
};

struct RenderOptions {
  std::uint64_t seed = 1;
  bool white_surfaces = false;
  // > 0: one bounce of interreflection, gathered over this many of the sky
  // pattern's directions: each hit static surface sends albedo/pi x its direct
  // irradiance (sun with a shadow ray, sky as if unoccluded: (1 + n_z)/2).
  // The walker neither receives nor sends it. 0 = none (the estimator's
  // paper model exactly).
  int indirect_samples = 0;
};

// One bounce of interreflection at p (normal n): E_ind = integral of L(hit)
// (n.d) d(omega) over every stride-th of the `count` cosine-weighted `dirs`
// (about `wanted` of them), L(hit) = albedo/pi x the hit static surface's sun
// (shadow ray) and open sky ((1 + n_z)/2). Renderer units per channel.
cv::Vec3f indirect_irradiance(const Scene& scene, const cv::Vec3d& p, const cv::Vec3d& n,
                              const cv::Vec3d* dirs, int count, int wanted, const Lighting& light, double fx,
                              const RenderOptions& options);

StaticView render_static(const Scene& scene, const ViewCamera& camera, int view, const Lighting& light,
                         const HemispherePatterns& patterns, const RenderOptions& options);

// One rendered frame of one view. Maps are the image's size.
struct FrameRender {
  cv::Mat radiance;    // CV_32FC3, RGB
  cv::Mat depth_m;     // CV_32F planar depth (camera z); NaN = sky
  cv::Mat normal;      // CV_32FC3 ENU unit normal; NaN = sky
  cv::Mat sun_shadow;  // CV_8U 255 = surface not lit directly
  cv::Mat occluder;    // CV_8U 255 = sees the walker
  cv::Mat wet;         // CV_8U 255 = sees an active wet patch
  cv::Mat vsky;        // CV_32F V_sky used for shading (with the walker); NaN = sky
};

FrameRender render_frame(const Scene& scene, const StaticView& base, const Lighting& light, int frame,
                         int frame_count, const HemispherePatterns& patterns,
                         const HemispherePatterns& occluder_patterns, const RenderOptions& options);

// Fraction of `count` local directions (frame n) above the horizon and free
// of the static scene (and of the walker, when given); with `shape`, the sum
// of its f(d) over the free directions / count goes to *weighted.
double sky_visibility(const Scene& scene, const PlacedWalker* walker, const cv::Vec3d& p, const cv::Vec3d& n,
                      const cv::Vec3d* dirs, int count, const SkyShape* shape = nullptr,
                      double* weighted = nullptr);

PlacedWalker place_walker(const Scene& scene, int frame, int frame_count);

}  // namespace probeless::synth
