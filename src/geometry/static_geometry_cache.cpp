// Dense V_sky of the static scene, recomputed only when pose or depth change.
#include "probeless/error.hpp"
#include "probeless/geometry.hpp"

#include <cmath>
#include <numbers>

namespace probeless {

StaticGeometryCache::StaticGeometryCache(CameraIntrinsics camera, NormalConfig normals, VskyConfig vsky,
                                         CacheConfig cache)
    : camera_(std::move(camera)), normal_config_(normals), vsky_config_(vsky), cache_config_(cache) {}

namespace {

// Angle of the relative rotation Ra^T Rb, degrees.
double rotation_angle_deg(const cv::Matx33d& a, const cv::Matx33d& b) {
  const cv::Matx33d d = a.t() * b;
  const double c = std::clamp((cv::trace(d) - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c) * 180.0 / std::numbers::pi;
}

}  // namespace

bool StaticGeometryCache::needs_update(const cv::Mat& depth, const Pose& pose) const {
  if (vsky_.empty() || depth.size() != depth_.size()) return true;
  if (rotation_angle_deg(pose.R_world_from_camera, pose_.R_world_from_camera) >
      cache_config_.max_rotation_deg)
    return true;
  if (cv::norm(pose.camera_position_m - pose_.camera_position_m) > cache_config_.max_translation_m)
    return true;
  std::size_t changed = 0;
  const float tol = cache_config_.depth_tolerance_rel;
  for (int y = 0; y < depth.rows; ++y) {
    const float* a = depth.ptr<float>(y);
    const float* b = depth_.ptr<float>(y);
    for (int x = 0; x < depth.cols; ++x) {
      const bool fa = std::isfinite(a[x]), fb = std::isfinite(b[x]);
      if (fa != fb || (fa && std::abs(a[x] - b[x]) > tol * b[x])) ++changed;
    }
  }
  return static_cast<double>(changed) >
         cache_config_.max_changed_fraction * static_cast<double>(depth.total());
}

bool StaticGeometryCache::update(const cv::Mat& static_depth, const Pose& pose) {
  if (static_depth.empty() || static_depth.type() != CV_32FC1)
    throw InputError("StaticGeometryCache::update", 0, "static depth must be a non-empty CV_32FC1 map");
  if (!needs_update(static_depth, pose)) return false;
  depth_ = static_depth.clone();
  pose_ = pose;
  normals_ = estimate_normals(depth_, camera_, pose_, normal_config_);
  vsky_ = sky_view_factor(depth_, normals_, camera_, pose_, vsky_config_);
  ++recomputations_;
  return true;
}

}  // namespace probeless
