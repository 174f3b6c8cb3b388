#include "pipeline/occluder_radiance.hpp"

#include "probeless/error.hpp"

#include <algorithm>
#include <cmath>

namespace probeless {

OccluderLight occluder_light_of(const Illumination& last, const cv::Vec3d& sun_enu) {
  OccluderLight light;
  if (!last.valid || !last.sun_present) return light;
  for (int c = 0; c < 3; ++c) {
    const double k = last.ratio_sun_over_sky[static_cast<std::size_t>(c)];
    const double a = last.ground_albedo[static_cast<std::size_t>(c)];
    if (!(std::isfinite(k) && k > 0) || !(std::isfinite(a) && a >= 0)) return light;
  }
  const double len = std::sqrt(sun_enu.dot(sun_enu));
  if (!(len > 0)) return light;
  light.active = true;
  light.sun_enu = sun_enu / len;
  light.k = last.ratio_sun_over_sky;
  light.ground_albedo = last.ground_albedo;
  return light;
}

double unsunlit_fraction(const cv::Vec3d& n, const cv::Vec3d& sun_enu, double k, double ground_albedo) {
  const double nz = std::clamp(n[2], -1.0, 1.0);
  const double sky = 0.5 * (1.0 + nz);
  const double bounce = ground_albedo * (1.0 + k * std::max(0.0, sun_enu[2])) * 0.5 * (1.0 - nz);
  const double sun = k * std::max(0.0, n.dot(sun_enu));
  const double shaded = sky + bounce;
  return shaded + sun > 0 ? shaded / (shaded + sun) : 1.0;
}

namespace {

// A vertical surface facing the camera at pixel (x, y): minus the viewing
// ray, in the world, with its vertical part taken out.
cv::Vec3d facing_camera(int x, int y, const CameraIntrinsics& camera, const Pose& pose) {
  const cv::Vec3d ray((x - camera.cx) / camera.fx, (y - camera.cy) / camera.fy, 1.0);
  cv::Vec3d n = -(pose.R_world_from_camera * ray);
  n[2] = 0;
  const double len = std::sqrt(n.dot(n));
  return len > 0 ? n / len : cv::Vec3d(0, 0, 0);
}

}  // namespace

cv::Mat unsunlit_radiance(const cv::Mat& linear_rgb, const cv::Mat& normals_world, const cv::Mat& object,
                          const CameraIntrinsics& camera, const Pose& pose, const OccluderLight& light,
                          cv::Mat* buffer) {
  if (!light.active || object.empty() || linear_rgb.empty()) return linear_rgb;
  if (linear_rgb.type() != CV_32FC3 || object.type() != CV_32FC1 || object.size() != linear_rgb.size() ||
      normals_world.type() != CV_32FC3 || normals_world.size() != linear_rgb.size())
    throw InputError("unsunlit_radiance", 0,
                     "linear_rgb and normals_world must be CV_32FC3 and object CV_32FC1, all of one size");
  cv::Mat own;
  cv::Mat& copy = buffer != nullptr ? *buffer : own;
  linear_rgb.copyTo(copy);
  cv::Mat out = copy;
  for (int y = 0; y < out.rows; ++y) {
    const float* o = object.ptr<float>(y);
    const cv::Vec3f* nw = normals_world.ptr<cv::Vec3f>(y);
    cv::Vec3f* p = out.ptr<cv::Vec3f>(y);
    for (int x = 0; x < out.cols; ++x) {
      if (!(o[x] > 0)) continue;
      cv::Vec3d n(nw[x][0], nw[x][1], nw[x][2]);
      const double len = std::sqrt(n.dot(n));
      n = std::isfinite(len) && len > 0.5 ? n / len : facing_camera(x, y, camera, pose);
      for (int c = 0; c < 3; ++c) {
        const auto i = static_cast<std::size_t>(c);
        p[x][c] *=
            static_cast<float>(unsunlit_fraction(n, light.sun_enu, light.k[i], light.ground_albedo[i]));
      }
    }
  }
  return out;
}

}  // namespace probeless
