// Internal: the snapshot's maps sampled on the mesh grid, with the pinhole
// camera of that grid, so the depth-buffer marcher runs on the grid itself.
#pragma once

#include "probeless/scene_model.hpp"

namespace probeless::render {

struct SceneGrid {
  int step = 1;
  CameraIntrinsics camera;  // of the grid: fx / step, cx' = (cx - step / 2) / step
  cv::Mat depth;            // CV_32FC1
  cv::Mat normals;          // CV_32FC3 (ENU)
  cv::Mat vsky;             // CV_32FC1
  cv::Mat linear;           // CV_32FC3: the image averaged over each cell
};

// Throws InputError on empty or mismatched maps, or a step below 1.
SceneGrid sample_grid(const SceneSnapshot& snapshot, int step);

// Radiance of each grid vertex of albedo `albedo` under `light` (see
// build_scene_model), with `bounces` interreflection bounces.
cv::Mat render_grid(const SceneGrid& grid, const Pose& pose, const cv::Mat& albedo,
                    const cv::Mat& sun_visible, const Illumination& light, int bounces,
                    const VskyConfig& rays);

}  // namespace probeless::render
