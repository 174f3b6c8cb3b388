// Analytic scenes for the geometry tests: a pinhole camera looking at a ground
// plane (z = 0) and optionally a vertical wall (y = wall_y, 0 <= z <= wall_h),
// rendered to planar depth by ray casting.
#pragma once

#include "probeless/rig.hpp"

#include <opencv2/core.hpp>

#include <cmath>
#include <limits>

namespace probeless::test {

inline CameraIntrinsics test_camera(int w = 320, int h = 240, double fx = 160) {
  CameraIntrinsics c;
  c.width = w;
  c.height = h;
  c.fx = c.fy = fx;
  c.cx = (w - 1) / 2.0;
  c.cy = (h - 1) / 2.0;
  c.baseline_m = 0.12;
  return c;
}

// Camera at height `height` looking north (+y), pitched down by pitch_deg.
inline Pose looking_north(double height, double pitch_deg) {
  const double p = pitch_deg * CV_PI / 180.0;
  // Camera axes in world: x = east, z = forward (north, pitched down), y = down-ish.
  const cv::Vec3d x(1, 0, 0), z(0, std::cos(p), -std::sin(p));
  const cv::Vec3d y = z.cross(x);
  Pose pose;
  pose.R_world_from_camera = cv::Matx33d(x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]);
  pose.camera_position_m = {0, 0, height};
  return pose;
}

struct Scene {
  bool ground = true;
  bool wall = false;
  double wall_y = 5, wall_h = 1e6;
};

// Planar depth (camera z), NaN where the ray sees sky.
inline cv::Mat render_depth(const Scene& s, const CameraIntrinsics& c, const Pose& pose) {
  cv::Mat depth(c.height, c.width, CV_32F);
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      const cv::Vec3d rc((u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0);  // z = 1: t is planar depth
      const cv::Vec3d d = pose.R_world_from_camera * rc;
      const cv::Vec3d o = pose.camera_position_m;
      double best = std::numeric_limits<double>::infinity();
      if (s.ground && d[2] < 0) best = std::min(best, -o[2] / d[2]);
      if (s.wall && d[1] > 0) {
        const double t = (s.wall_y - o[1]) / d[1];
        const double z = o[2] + t * d[2];
        if (t > 0 && z >= 0 && z <= s.wall_h) best = std::min(best, t);
      }
      depth.at<float>(v, u) = std::isfinite(best) ? static_cast<float>(best) : NAN;
    }
  return depth;
}

// Pixel of a world point (rounded), for picking test points.
inline cv::Point project(const cv::Vec3d& pw, const CameraIntrinsics& c, const Pose& pose) {
  const cv::Vec3d pc = pose.R_world_from_camera.t() * (pw - pose.camera_position_m);
  return {static_cast<int>(std::lround(c.fx * pc[0] / pc[2] + c.cx)),
          static_cast<int>(std::lround(c.fy * pc[1] / pc[2] + c.cy))};
}

}  // namespace probeless::test
