// Internal: the dense V_sky of sky_view_factor, kept together with what each
// of its values was computed from, so that after a change of the depth or the
// normals at some pixels only the values that depend on them are computed
// again, and the result is the one a computation from scratch would give.
//
// What a value depends on (sky_view_factor.cpp computes it this way):
// - A grid node (every dense_stride-th pixel) is marched: its V_sky is a
//   function of its own depth and normal and of the depth at every pixel one
//   of its rays read before it ended (a hit, leaving the view, or the last
//   step). Rays run up to max_distance_m, so a node can depend on pixels
//   anywhere in the image, and on no others than those it read.
// - Any other pixel is a blend of the four grid nodes around it, weighted by
//   their likeness to the pixel (depth and normal): a function of its own depth
//   and normal and of the four nodes' values, depths and normals; where no node
//   is alike it is marched itself (a fallback), like a node.
// A node's V_sky is V_open times the share of its above-horizon rays that
// leave the view or the march unoccluded (the others do not enter V_sky and
// are not marched): each ray is a function of the node's own depth and normal
// and of the depth at the pixels its steps read, one pixel a step. A tracking
// field keeps, per node and direction, whether the ray was open and the image
// cell of its last read pixel (RayRecord, two bytes). An update projects each
// ray's steps again up to where its march stopped (no depth is read) and
// marches again only the rays that read a changed depth pixel, all rays of a
// node whose own depth or normal changed, and counts the node's open rays
// again. A fallback keeps the same records per ray: an update marches again
// only its rays that read a changed depth pixel (all of them when its own
// depth or normal changed), and blends again every pixel around a node that
// changed (a pixel that stays a fallback keeps its records: its value does
// not depend on the nodes').
#pragma once

#include "hemisphere_marcher.hpp"

#include <cstdint>
#include <vector>

namespace probeless::hemisphere {

struct FieldUpdate {
  std::size_t nodes = 0;              // grid nodes with a ray marched again
  std::size_t own = 0;                // of those, nodes whose own depth or normal changed (every ray marched)
  std::size_t rays = 0;               // above-horizon node rays marched again
  std::size_t node_rays = 0;          // above-horizon node rays of the grid
  std::size_t pixels = 0;             // pixels whose value was computed again
  std::size_t fallbacks = 0;          // pixels marched directly (tested for a changed read, in an update)
  std::size_t fallback_rays = 0;      // their above-horizon rays marched again
  std::size_t fallback_sky_rays = 0;  // their above-horizon rays
};

class SkyViewField {
 public:
  // With `track`, what each march read is kept for update(); without, update()
  // is not available (sky_view_factor's one-off computation).
  SkyViewField(const CameraIntrinsics& camera, const Pose& pose, const VskyConfig& config, bool track);

  // Every value from scratch.
  FieldUpdate compute(const cv::Mat& depth, const cv::Mat& normals_world);

  // The maps of the last compute() or update(), changed exactly at the
  // non-zero pixels of depth_changed and normal_changed (CV_8U masks): the
  // values that depend on those pixels are computed again, so vsky() is then
  // compute(depth, normals_world)'s. Needs `track`.
  FieldUpdate update(const cv::Mat& depth, const cv::Mat& normals_world, const cv::Mat& depth_changed,
                     const cv::Mat& normal_changed);

  // A map that compute() and update() replace instead of editing: a reader
  // may keep it (shallow) while the next update runs.
  const cv::Mat& vsky() const { return vsky_; }

 private:
  struct Maps {  // one call's inputs and the marcher over them
    const cv::Mat& depth;
    const cv::Mat& normals;
    Marcher marcher;
  };
  class ChangedCells;  // where an update's changed depth pixels lie (.cpp)
  struct NodeRays;     // the rays of one node, as Marcher::sample builds them (.cpp)
  // One ray's record: kOpenBit when it left the view or the march unoccluded,
  // and the cell (cell_shift_) of its last read pixel; kNothingRead when it
  // read no pixel (or lies below the horizon).
  using RayRecord = std::uint16_t;
  static constexpr RayRecord kOpenBit = 0x8000, kNothingRead = 0xFFFF;
  struct RowFallbacks {  // the marched pixels of one row and their rays' records (directions_ each)
    std::vector<int> xs;
    std::vector<RayRecord> rays;
  };

  void size_to(cv::Size map);
  int node_x(int gx) const { return std::min(gx * stride_, size_.width - 1); }
  int node_y(int gy) const { return std::min(gy * stride_, size_.height - 1); }
  float march(const Maps& maps, int x, int y) const;
  struct RayCounts {
    std::size_t marched = 0, sky = 0;  // rays marched; above-horizon rays
  };
  bool read_change(const NodeRays& node, const cv::Vec3f& d, RayRecord rec,
                   const ChangedCells& changed) const;
  float march_rays(const Maps& maps, int x, int y, RayRecord* records, const ChangedCells* changed,
                   RayCounts& counts) const;
  RayRecord* node_rays(int g) { return track_ ? &rays_[static_cast<std::size_t>(g) * directions_] : nullptr; }
  void update_nodes(const Maps& maps, const cv::Mat& own_changed, const ChangedCells& cells,
                    std::vector<int>& changed_nodes, FieldUpdate& counts);
  float blend(const Maps& maps, int x, int y, bool& marched) const;
  void march_nodes(const Maps& maps, FieldUpdate& counts);
  void redo_row(const Maps& maps, int y, const uchar* redo, const uchar* own, const ChangedCells* changed,
                FieldUpdate& counts);
  void redo_rows(const Maps& maps, const cv::Mat& redo, const cv::Mat& own, const ChangedCells* changed,
                 FieldUpdate& counts);
  cv::Mat pixels_to_redo(const cv::Mat& own_changed, const std::vector<int>& changed_nodes) const;

  CameraIntrinsics camera_;
  Pose pose_;
  VskyConfig config_;
  // What Marcher::sample builds its rays from (hemisphere_marcher.cpp), in
  // the same float arithmetic, so that a node's rays are its rays.
  float fx_, fy_, cx_, cy_;
  cv::Matx33f R_cw_;
  std::vector<cv::Vec3f> local_dirs_;
  std::vector<float> t_;
  bool track_;
  int stride_;
  cv::Size size_;
  int gw_ = 0, gh_ = 0;  // grid nodes per row and column
  int directions_;
  int cell_shift_ = 0;                   // RayRecord cells: 2^cell_shift_ px squares, at most 0x7FFF of them
  cv::Mat grid_;                         // CV_32F gh x gw node values
  std::vector<RayRecord> rays_;          // gw * gh * directions_ records
  std::vector<RowFallbacks> fallbacks_;  // one per row
  cv::Mat vsky_;
};

}  // namespace probeless::hemisphere
