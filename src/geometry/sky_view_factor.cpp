// Dense V_sky computed once (the method and what each value depends on:
// sky_view_field.hpp; StaticGeometryCache keeps one up to date instead).
#include "sky_view_field.hpp"

#include "probeless/geometry.hpp"

namespace probeless {

cv::Mat sky_view_factor(const cv::Mat& depth, const cv::Mat& normals_world, const CameraIntrinsics& camera,
                        const Pose& pose, const VskyConfig& config) {
  hemisphere::SkyViewField field(camera, pose, config, false);
  field.compute(depth, normals_world);
  return field.vsky();
}

}  // namespace probeless
