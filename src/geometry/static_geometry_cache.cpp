// Dense V_sky of the static scene, brought up to date per pixel where the
// static depth changed, and recomputed whole when the pose changes.
#include "probeless/error.hpp"
#include "probeless/geometry.hpp"
#include "sky_view_field.hpp"

#include <cmath>
#include <numbers>

namespace probeless {

StaticGeometryCache::StaticGeometryCache(CameraIntrinsics camera, NormalConfig normals, VskyConfig vsky,
                                         CacheConfig cache)
    : camera_(std::move(camera)), normal_config_(normals), vsky_config_(vsky), cache_config_(cache) {}
StaticGeometryCache::StaticGeometryCache(StaticGeometryCache&&) noexcept = default;
StaticGeometryCache& StaticGeometryCache::operator=(StaticGeometryCache&&) noexcept = default;
StaticGeometryCache::~StaticGeometryCache() = default;

namespace {

// Angle of the relative rotation Ra^T Rb, degrees.
double rotation_angle_deg(const cv::Matx33d& a, const cv::Matx33d& b) {
  const cv::Matx33d d = a.t() * b;
  const double c = std::clamp((cv::trace(d) - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c) * 180.0 / std::numbers::pi;
}

// A normal fitted again counts as changed beyond this per component (0.6-1
// deg); within it the cached normal is kept, with its V_sky rays. The plane
// fits sum over an integral image of the whole map and are accepted against
// its median residual, so a change anywhere moves fits far from it, most by
// tenths of a degree. That is far below what V_sky resolves: a normal turned
// by d moves V_open = (1 + n_z) / 2 by at most d / 2 and every ray by d,
// against the direction spiral's spacing of sqrt(pi / directions) (0.18 rad
// at 96 directions) and the stereo normals' own error of degrees.
constexpr float kNormalTolerance = 0.01f;

bool same_normal(const cv::Vec3f& a, const cv::Vec3f& b) {
  const bool fa = std::isfinite(a[0]), fb = std::isfinite(b[0]);
  if (fa != fb) return false;
  return !fa || (std::abs(a[0] - b[0]) <= kNormalTolerance && std::abs(a[1] - b[1]) <= kNormalTolerance &&
                 std::abs(a[2] - b[2]) <= kNormalTolerance);
}

// Makes `fitted` the new normals: the old ones of `kept` where the fit moved
// them by no more than the tolerance, the fit where it did; returns 1 there.
// (Written into the fitted map, a new one, so no copy of the kept map is made.)
cv::Mat keep_unchanged_normals(cv::Mat& fitted, const cv::Mat& kept) {
  cv::Mat changed(fitted.size(), CV_8U);
  for (int y = 0; y < fitted.rows; ++y) {
    cv::Vec3f* f = fitted.ptr<cv::Vec3f>(y);
    const cv::Vec3f* k = kept.ptr<cv::Vec3f>(y);
    uchar* out = changed.ptr<uchar>(y);
    for (int x = 0; x < fitted.cols; ++x) {
      out[x] = !same_normal(f[x], k[x]);
      if (!out[x]) f[x] = k[x];
    }
  }
  return changed;
}

}  // namespace

bool StaticGeometryCache::pose_changed(const Pose& pose) const {
  return rotation_angle_deg(pose.R_world_from_camera, pose_.R_world_from_camera) >
             cache_config_.max_rotation_deg ||
         cv::norm(pose.camera_position_m - pose_.camera_position_m) > cache_config_.max_translation_m;
}

// 1 where the depth differs from the cached one beyond the tolerance.
cv::Mat StaticGeometryCache::changed_pixels(const cv::Mat& depth) const {
  cv::Mat changed(depth.size(), CV_8U);
  const float tol = cache_config_.depth_tolerance_rel;
  for (int y = 0; y < depth.rows; ++y) {
    const float* a = depth.ptr<float>(y);
    const float* b = depth_.ptr<float>(y);
    uchar* out = changed.ptr<uchar>(y);
    for (int x = 0; x < depth.cols; ++x) {
      const bool fa = std::isfinite(a[x]), fb = std::isfinite(b[x]);
      out[x] = fa != fb || (fa && std::abs(a[x] - b[x]) > tol * b[x]);
    }
  }
  return changed;
}

void StaticGeometryCache::recompute(const cv::Mat& depth, const Pose& pose) {
  depth_ = depth.clone();
  pose_ = pose;
  normals_ = estimate_normals(depth_, camera_, pose_, normal_config_);
  field_ = std::make_unique<hemisphere::SkyViewField>(camera_, pose_, vsky_config_, true);
  const hemisphere::FieldUpdate done = field_->compute(depth_, normals_);
  vsky_ = field_->vsky();  // shared: the field replaces its map on update
  ++recomputations_;
  last_ = CacheUpdate{true, depth.total(), depth.total(), done.nodes, done.pixels};
}

bool StaticGeometryCache::update(const cv::Mat& static_depth, const Pose& pose) {
  if (static_depth.empty() || static_depth.type() != CV_32FC1)
    throw InputError("StaticGeometryCache::update", 0, "static depth must be a non-empty CV_32FC1 map");
  last_ = CacheUpdate{};
  if (vsky_.empty() || static_depth.size() != depth_.size() || pose_changed(pose)) {
    recompute(static_depth, pose);
    return true;
  }
  const cv::Mat changed = changed_pixels(static_depth);
  const std::size_t count = static_cast<std::size_t>(cv::countNonZero(changed));
  const double total = static_cast<double>(depth_.total());
  if (count == 0 || static_cast<double>(count) <= cache_config_.min_changed_fraction * total) return false;
  if (static_cast<double>(count) > cache_config_.max_changed_fraction * total) {
    recompute(static_depth, pose);
    last_.changed_pixels = count;
    return true;
  }
  // New maps, not edits of the old ones: the maps handed out stay as they were.
  depth_ = depth_.clone();
  static_depth.copyTo(depth_, changed);
  cv::Mat fitted = estimate_normals(depth_, camera_, pose_, normal_config_);
  const cv::Mat normals_changed = keep_unchanged_normals(fitted, normals_);
  normals_ = std::move(fitted);
  const hemisphere::FieldUpdate done = field_->update(depth_, normals_, changed, normals_changed);
  vsky_ = field_->vsky();  // shared: the field replaces its map on update
  ++partial_updates_;
  last_ = CacheUpdate{false, count, static_cast<std::size_t>(cv::countNonZero(normals_changed)), done.nodes,
                      done.pixels};
  return true;
}

}  // namespace probeless
