// One frame's geometry: disparity (camera-supplied or computed), depth,
// points, normals, V_sky.
#include "probeless/error.hpp"
#include "probeless/geometry.hpp"

namespace probeless {

FrameGeometry compute_geometry(const Frame& frame, const Rig& rig, const Pose& pose_this_frame,
                               const GeometryConfig& config, StaticGeometryCache* cache) {
  FrameGeometry g;
  if (!frame.disparity.empty()) {
    if (frame.disparity.type() != CV_32FC1 || frame.disparity.size() != frame.left.size())
      throw InputError(
          "compute_geometry", 0,
          "frame " + std::to_string(frame.index) + ": disparity must be CV_32FC1 of the left image's size");
    g.disparity = frame.disparity;
  } else {
    g.disparity = compute_disparity(frame.left, frame.right, config.disparity);
  }
  g.depth = depth_from_disparity(g.disparity, rig.camera);
  g.points_world = points_world_from_depth(g.depth, rig.camera, pose_this_frame);
  // Fitted only where the depth differs from the cache's (its depth and
  // normals are of the frames before, at the same pose unless it recomputes).
  const bool reuse =
      cache && cache->normal_config() == config.normals && cache->pose_matches(pose_this_frame);
  g.normals_world = reuse ? estimate_normals(g.depth, rig.camera, pose_this_frame, config.normals,
                                             NormalReference{cache->depth(), cache->normals_world()})
                                .normals_world
                          : estimate_normals(g.depth, rig.camera, pose_this_frame, config.normals);
  if (cache) {
    cache->update(g.depth, pose_this_frame);
    g.vsky = cache->vsky();
  } else if (config.dense_vsky) {
    g.vsky = sky_view_factor(g.depth, g.normals_world, rig.camera, pose_this_frame, config.vsky);
  }
  return g;
}

}  // namespace probeless
