// The static scene as a renderer needs it for differential rendering (section
// 7 of the estimator's paper): a decimated mesh in world coordinates with
// normals, and the albedo of its surfaces, estimated by rendering the scene
// under the estimated light and dividing the rendering into the image.
#pragma once

#include "probeless/geometry.hpp"
#include "probeless/illumination.hpp"
#include "probeless/pipeline.hpp"
#include "probeless/rig.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace probeless {

struct SceneModelConfig {
  int step_px = 8;  // one mesh vertex per step_px x step_px pixels
  // No triangle across a depth step: one whose face is seen this edge-on
  // (|cos| of its normal to the view ray below this) joins two surfaces.
  float min_view_cos = 0.1f;
  int iterations = 4;  // render / divide rounds for the albedo
  // The albedo is relative to the estimate's level, which follows the
  // exposure and may be off by a factor, so it is not clamped at 1: the
  // rendering must give back the image wherever the estimate puts the level.
  // Beyond this it is a light, not a surface.
  float max_albedo = 4.0f;
  int bounces = 2;  // interreflection bounces in each rendering
  // The marcher for gathering and the sun's visibility (the balanced preset's steps and reach).
  VskyConfig rays = [] {
    VskyConfig c;
    c.steps = 32;
    c.max_distance_m = 40;
    return c;
  }();
};

// A grid mesh: vertex (i, j) = row i, column j of a grid_height x grid_width
// grid over the image, at pixel (j * step + step / 2, i * step + step / 2).
struct SceneModel {
  std::int64_t frame_index = -1;
  int grid_width = 0, grid_height = 0, step_px = 0;
  std::vector<cv::Vec3f> positions_enu;  // per vertex, metres; NaN where no surface
  std::vector<cv::Vec3f> normals_enu;    // per vertex, unit
  std::vector<cv::Vec2f> uv;             // per vertex: (x + 0.5) / W, (y + 0.5) / H of its pixel
  std::vector<std::uint32_t> indices;    // triangles, counter-clockwise seen from the camera, none edge-on
  cv::Mat albedo;  // CV_32FC3, grid-sized, linear in [0, max_albedo]; NaN where no surface
  // Image-sized: the image times the grid's albedo / image ratio (bilinear),
  // so the texture keeps the image's own detail within each cell (what the
  // scene renders back as the image); NaN where no surface.
  cv::Mat albedo_image;
  cv::Mat sun_visible;  // CV_32FC1, grid-sized: 1 sunlit, 0 shadowed by the scene
  // Mean relative change of the albedo at each iteration (its convergence).
  std::vector<double> albedo_change;
};

// Builds the mesh and estimates the albedo: A_0 = the image, then `iterations`
// times A_k+1 = clamp(A_k * image / render(A_k), 0, max_albedo), where render(A) is the
// radiance (camera units) A (D + G) / pi of each vertex under `light`:
// D = E_sky V_sky + E_sun max(0, n.s) sun_visible, and G the light of the
// scene's other surfaces gathered through the depth map from the rendering
// with one bounce fewer (the first bounce from A D / pi). Throws InputError
// naming what is wrong with the snapshot (empty or mismatched maps).
SceneModel build_scene_model(const SceneSnapshot& snapshot, const Illumination& light,
                             const SceneModelConfig& config = {});

}  // namespace probeless
