// Depth from disparity and 3-D points from depth (pinhole, OpenCV camera frame).
#include "probeless/error.hpp"
#include "probeless/geometry.hpp"

#include <opencv2/core/hal/intrin.hpp>

#include <cmath>
#include <limits>
#include <utility>

namespace probeless {

namespace {

void check_camera(const CameraIntrinsics& c, const char* where) {
  if (!(c.fx > 0) || !(c.fy > 0) || !std::isfinite(c.cx) || !std::isfinite(c.cy))
    throw InputError(where, 0, "camera intrinsics need fx, fy > 0 and finite cx, cy");
}

void check_map(const cv::Mat& m, const char* where, const char* what) {
  if (m.empty()) throw InputError(where, 0, std::string(what) + " is empty");
  if (m.type() != CV_32FC1) throw InputError(where, 0, std::string(what) + " must be CV_32FC1");
}

}  // namespace

cv::Mat depth_from_disparity(const cv::Mat& disparity, const CameraIntrinsics& camera, cv::Mat out) {
  check_map(disparity, "depth_from_disparity", "disparity");
  check_camera(camera, "depth_from_disparity");
  if (!(camera.baseline_m > 0)) throw InputError("depth_from_disparity", 0, "baseline_m must be positive");
  const float fb = static_cast<float>(camera.fx * camera.baseline_m);
  cv::Mat depth = std::move(out);
  depth.create(disparity.size(), CV_32F);  // keeps out's buffer when it fits
  const float inf = std::numeric_limits<float>::infinity();
  const cv::v_float32 vfb = cv::vx_setall_f32(fb), vzero = cv::vx_setzero_f32(),
                      vinf = cv::vx_setall_f32(inf), vnan = cv::vx_setall_f32(NAN);
  const int lanes = cv::v_float32::nlanes;
  for (int y = 0; y < disparity.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    float* z = depth.ptr<float>(y);
    int x = 0;
    // A row of lanes at a time: the same IEEE division as the tail's, and the
    // same tests (0 < v < Inf is v > 0 && isfinite(v); likewise for the depth).
    for (; x + lanes <= disparity.cols; x += lanes) {
      const cv::v_float32 v = cv::vx_load(d + x), zz = vfb / v;
      cv::v_store(z + x, cv::v_select((v > vzero) & (v < vinf) & (zz > vzero) & (zz < vinf), zz, vnan));
    }
    for (; x < disparity.cols; ++x) {
      const float v = d[x];
      // v > 0 is false for NaN; Inf disparity gives 0 depth, which is no depth either.
      const float zz = v > 0 && std::isfinite(v) ? fb / v : NAN;
      z[x] = std::isfinite(zz) && zz > 0 ? zz : NAN;
    }
  }
  return depth;
}

cv::Mat disparity_from_depth(const cv::Mat& depth, const CameraIntrinsics& camera) {
  check_map(depth, "disparity_from_depth", "depth");
  check_camera(camera, "disparity_from_depth");
  if (!(camera.baseline_m > 0)) throw InputError("disparity_from_depth", 0, "baseline_m must be positive");
  const double fb = camera.fx * camera.baseline_m;
  cv::Mat disparity(depth.size(), CV_32F);
  for (int y = 0; y < depth.rows; ++y) {
    const float* z = depth.ptr<float>(y);
    float* d = disparity.ptr<float>(y);
    for (int x = 0; x < depth.cols; ++x) d[x] = disparity_at(fb, z[x]);
  }
  return disparity;
}

cv::Mat points_camera_from_depth(const cv::Mat& depth, const CameraIntrinsics& camera) {
  check_map(depth, "points_camera_from_depth", "depth");
  check_camera(camera, "points_camera_from_depth");
  const float ifx = static_cast<float>(1.0 / camera.fx), ify = static_cast<float>(1.0 / camera.fy);
  const float cx = static_cast<float>(camera.cx), cy = static_cast<float>(camera.cy);
  cv::Mat pts(depth.size(), CV_32FC3);
  for (int y = 0; y < depth.rows; ++y) {
    const float* z = depth.ptr<float>(y);
    cv::Vec3f* p = pts.ptr<cv::Vec3f>(y);
    const float ry = (static_cast<float>(y) - cy) * ify;
    for (int x = 0; x < depth.cols; ++x) {
      const float zz = std::isfinite(z[x]) && z[x] > 0 ? z[x] : NAN;
      p[x] = cv::Vec3f((static_cast<float>(x) - cx) * ifx * zz, ry * zz, zz);
    }
  }
  return pts;
}

cv::Mat points_world_from_depth(const cv::Mat& depth, const CameraIntrinsics& camera, const Pose& pose) {
  cv::Mat pts = points_camera_from_depth(depth, camera);
  const cv::Matx33f R(pose.R_world_from_camera);
  const cv::Vec3f t(pose.camera_position_m);
  pts.forEach<cv::Vec3f>([&](cv::Vec3f& p, const int*) { p = R * p + t; });
  return pts;
}

}  // namespace probeless
