// Sparse hemisphere gathering (V_sky, M, G at given pixels) and its fill colour.
#include "hemisphere_marcher.hpp"

#include "probeless/error.hpp"
#include "probeless/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace probeless {

cv::Vec3f mean_upward_rgb(const cv::Mat& normals_world, const cv::Mat& linear_rgb, float min_normal_z) {
  if (normals_world.type() != CV_32FC3 || linear_rgb.type() != CV_32FC3 ||
      normals_world.size() != linear_rgb.size())
    throw InputError("mean_upward_rgb", 0, "normals_world and linear_rgb must be CV_32FC3 of one size");
  cv::Vec3d sum(0, 0, 0);
  std::size_t count = 0;
  for (int y = 0; y < normals_world.rows; ++y) {
    const cv::Vec3f* n = normals_world.ptr<cv::Vec3f>(y);
    const cv::Vec3f* c = linear_rgb.ptr<cv::Vec3f>(y);
    for (int x = 0; x < normals_world.cols; ++x) {
      if (!(n[x][2] > min_normal_z)) continue;
      if (!std::isfinite(c[x][0]) || !std::isfinite(c[x][1]) || !std::isfinite(c[x][2])) continue;
      sum += cv::Vec3d(c[x]);
      ++count;
    }
  }
  if (count == 0) return {NAN, NAN, NAN};
  return cv::Vec3f(sum / static_cast<double>(count));
}

std::vector<HemisphereSample> gather_hemisphere(const std::vector<cv::Point>& pixels, const cv::Mat& depth,
                                                const cv::Mat& normals_world, const cv::Mat& linear_rgb,
                                                const CameraIntrinsics& camera, const Pose& pose,
                                                const VskyConfig& config, std::optional<cv::Vec3f> fill_rgb,
                                                const cv::Mat& occluder_thickness_m) {
  hemisphere::check_inputs("gather_hemisphere", depth, normals_world, camera, config);
  if (linear_rgb.type() != CV_32FC3 || linear_rgb.size() != depth.size())
    throw InputError("gather_hemisphere", 0, "linear_rgb must be CV_32FC3 of the depth map's size");
  if (!occluder_thickness_m.empty() &&
      (occluder_thickness_m.type() != CV_32FC1 || occluder_thickness_m.size() != depth.size()))
    throw InputError("gather_hemisphere", 0, "occluder_thickness_m must be CV_32FC1 of the depth map's size");
  std::vector<HemisphereSample> out(pixels.size());
  if (pixels.empty()) return out;
  const hemisphere::Marcher m(depth, camera, pose, config, occluder_thickness_m,
                              config.front_faces_only ? normals_world : cv::Mat());
  const cv::Vec3f fill = fill_rgb ? *fill_rgb : mean_upward_rgb(normals_world, linear_rgb);
  const int n = static_cast<int>(pixels.size());
  cv::parallel_for_(
      cv::Range(0, n),
      [&](const cv::Range& r) {
        for (int i = r.start; i < r.end; ++i) {
          const cv::Point p = pixels[static_cast<std::size_t>(i)];
          if (p.x < 0 || p.y < 0 || p.x >= depth.cols || p.y >= depth.rows) continue;
          out[static_cast<std::size_t>(i)] =
              m.sample(p.x, p.y, normals_world.ptr<cv::Vec3f>(p.y)[p.x], linear_rgb, fill);
        }
      },
      std::max(1.0, n / 256.0));
  return out;
}

}  // namespace probeless
