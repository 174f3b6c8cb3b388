// Whether each pixel's surface point sees the sun: one ray through the depth
// buffer towards it, with the occlusion test of the hemisphere marcher.
#include "hemisphere_marcher.hpp"
#include "probeless/error.hpp"

#include <cmath>

namespace probeless {

cv::Mat sun_visibility(const cv::Mat& depth, const cv::Mat& normals_world, const CameraIntrinsics& camera,
                       const Pose& pose, const cv::Vec3d& sun_enu, const VskyConfig& config) {
  hemisphere::check_inputs("sun_visibility", depth, normals_world, camera, config);
  const double len = cv::norm(sun_enu);
  if (!(len > 0) || !std::isfinite(len))
    throw InputError("sun_visibility", 0, "the sun direction is not a finite non-zero vector");
  const cv::Matx33f R_cw = cv::Matx33f(pose.R_world_from_camera).t();
  const cv::Vec3f d = R_cw * cv::Vec3f(sun_enu / len);
  const hemisphere::Marcher marcher(depth, camera, pose, config);
  const float fx = static_cast<float>(camera.fx), fy = static_cast<float>(camera.fy);
  const float cx = static_cast<float>(camera.cx), cy = static_cast<float>(camera.cy);
  cv::Mat vis(depth.size(), CV_32FC1, cv::Scalar(NAN));
  cv::parallel_for_(cv::Range(0, depth.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const float* z = depth.ptr<float>(y);
      const cv::Vec3f* n = normals_world.ptr<cv::Vec3f>(y);
      float* out = vis.ptr<float>(y);
      for (int x = 0; x < depth.cols; ++x) {
        if (!(std::isfinite(z[x]) && z[x] > 0) || !std::isfinite(n[x][0])) continue;
        const cv::Vec3f xc((static_cast<float>(x) - cx) * z[x] / fx, (static_cast<float>(y) - cy) * z[x] / fy,
                           z[x]);
        // Lifted off the surface along its normal, as the hemisphere rays are.
        const cv::Vec3f o = xc + config.start_offset_m * (R_cw * n[x]);
        out[x] = marcher.march(o, d).hit ? 0.0f : 1.0f;
      }
    }
  });
  return vis;
}

}  // namespace probeless
