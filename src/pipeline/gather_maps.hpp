// Internal: the maps that per-sample hemisphere gathering (V_sky and indirect
// light at shadow pixels) marches through, at a reduced resolution, and a short
// history of them so a shadow pixel's lit (reference) frame can be gathered in
// its own geometry: the moving object stood elsewhere then.
#pragma once

#include "probeless/mat_pool.hpp"
#include "probeless/rig.hpp"
#include "probeless/time.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <deque>
#include <limits>

namespace probeless {

struct GatherMaps {
  std::int64_t index = -1;
  TimePoint t;
  double scale = 1;         // map pixels per full-resolution pixel
  CameraIntrinsics camera;  // intrinsics at this resolution
  Pose pose;
  cv::Mat depth;          // CV_32F metres (nearest-neighbour resampled: no blending across edges)
  cv::Mat normals_world;  // CV_32FC3
  cv::Mat linear_rgb;     // CV_32FC3 (area-averaged)

  // A full-resolution pixel in map coordinates (pixel centres at integers).
  cv::Point to_map(int x, int y) const;

  // The fill colour of unseen ground, mean_upward_rgb of these maps: a pass
  // over the whole map, made on first use and kept with the maps (a lit
  // frame's maps serve the gathers of later frames), again only if the maps
  // now point at other buffers. Not for two threads at once.
  cv::Vec3f fill_rgb() const;

 private:
  struct FillCache {
    const std::uint8_t* normals = nullptr;  // the buffers it was computed from
    const std::uint8_t* rgb = nullptr;
    cv::Vec3f value;
  };
  mutable FillCache fill_;
};

// The maps are written into buffers from pool when given (they outlive the
// frame in a GatherHistory, so each frame needs buffers no one else holds).
GatherMaps make_gather_maps(std::int64_t index, TimePoint t, double scale, const CameraIntrinsics& camera,
                            const Pose& pose, const cv::Mat& depth, const cv::Mat& normals_world,
                            const cv::Mat& linear_rgb, MatPool* pool = nullptr);

// A bounded history of GatherMaps. Entries are kept at least min_spacing_s
// apart, so a high frame rate does not push the lag's reference out, and no
// longer than max_age_s behind the newest (an entry no later find can return
// holds 2 MB of maps for nothing).
class GatherHistory {
 public:
  GatherHistory(std::size_t capacity, double min_spacing_s,
                double max_age_s = std::numeric_limits<double>::infinity())
      : capacity_(capacity), spacing_s_(min_spacing_s), max_age_s_(max_age_s) {}
  void push(GatherMaps maps);
  // The entry with this frame index, else the one nearest in time within tolerance_s; nullptr if none.
  const GatherMaps* find(std::int64_t index, TimePoint t, double tolerance_s) const;
  void clear() { entries_.clear(); }
  std::size_t size() const { return entries_.size(); }

 private:
  std::size_t capacity_;
  double spacing_s_;
  double max_age_s_;
  std::deque<GatherMaps> entries_;
};

}  // namespace probeless
