#include "pipeline/gather_maps.hpp"

#include "probeless/geometry.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace probeless {

cv::Point GatherMaps::to_map(int x, int y) const {
  // Pixel centres: full-res centre x maps to (x + 0.5) * scale - 0.5.
  const int mx = static_cast<int>(std::lround((x + 0.5) * scale - 0.5));
  const int my = static_cast<int>(std::lround((y + 0.5) * scale - 0.5));
  return {std::clamp(mx, 0, depth.cols - 1), std::clamp(my, 0, depth.rows - 1)};
}

cv::Vec3f GatherMaps::fill_rgb() const {
  if (fill_.normals != normals_world.data || fill_.rgb != linear_rgb.data || fill_.rgb == nullptr) {
    fill_.value = mean_upward_rgb(normals_world, linear_rgb);
    fill_.normals = normals_world.data;
    fill_.rgb = linear_rgb.data;
  }
  return fill_.value;
}

namespace {

// cv::resize's INTER_NEAREST source index of each of `dst` indices: floor(i
// / (dst / src)) in double, clamped to the source; the same mapping, so the
// same maps.
void nearest_indices(int dst, int src, std::vector<int>& index) {
  const double inverse = 1.0 / (static_cast<double>(dst) / src);
  index.resize(static_cast<std::size_t>(dst));
  for (int i = 0; i < dst; ++i) index[static_cast<std::size_t>(i)] = std::min(cvFloor(i * inverse), src - 1);
}

// The depth (CV_32F) and the normals (CV_32FC3) at `size` by nearest
// sampling, both in one pass over the output rows: cv::resize's
// INTER_NEAREST of each, without its two passes of a generic pixel copy.
void nearest_depth_normals(const cv::Mat& depth, const cv::Mat& normals, cv::Size size, cv::Mat& depth_out,
                           cv::Mat& normals_out) {
  depth_out.create(size, CV_32F);
  normals_out.create(size, CV_32FC3);
  std::vector<int> xs, ys;
  nearest_indices(size.width, depth.cols, xs);
  nearest_indices(size.height, depth.rows, ys);
  for (int y = 0; y < size.height; ++y) {
    const int sy = ys[static_cast<std::size_t>(y)];
    const float* d = depth.ptr<float>(sy);
    const auto* n = normals.ptr<cv::Vec3f>(sy);
    float* od = depth_out.ptr<float>(y);
    auto* on = normals_out.ptr<cv::Vec3f>(y);
    for (int x = 0; x < size.width; ++x) {
      const int sx = xs[static_cast<std::size_t>(x)];
      od[x] = d[sx];
      on[x] = n[sx];
    }
  }
}

}  // namespace

GatherMaps make_gather_maps(std::int64_t index, TimePoint t, double scale, const CameraIntrinsics& camera,
                            const Pose& pose, const cv::Mat& depth, const cv::Mat& normals_world,
                            const cv::Mat& linear_rgb, MatPool* pool) {
  GatherMaps m;
  m.index = index;
  m.t = t;
  m.pose = pose;
  const cv::Size size(std::max(1, static_cast<int>(std::lround(depth.cols * scale))),
                      std::max(1, static_cast<int>(std::lround(depth.rows * scale))));
  m.scale = static_cast<double>(size.width) / depth.cols;
  m.camera = camera;
  m.camera.width = size.width;
  m.camera.height = size.height;
  m.camera.fx = camera.fx * m.scale;
  m.camera.fy = camera.fy * m.scale;
  m.camera.cx = (camera.cx + 0.5) * m.scale - 0.5;
  m.camera.cy = (camera.cy + 0.5) * m.scale - 0.5;
  if (pool != nullptr) {
    // create() in copyTo and resize keeps a buffer of the right size and type.
    m.depth = pool->take(size, depth.type());
    m.normals_world = pool->take(size, normals_world.type());
    m.linear_rgb = pool->take(size, linear_rgb.type());
  }
  if (size == depth.size()) {
    depth.copyTo(m.depth);
    normals_world.copyTo(m.normals_world);
    linear_rgb.copyTo(m.linear_rgb);
  } else {
    if (depth.type() == CV_32F && normals_world.type() == CV_32FC3 && normals_world.size() == depth.size()) {
      nearest_depth_normals(depth, normals_world, size, m.depth, m.normals_world);
    } else {
      cv::resize(depth, m.depth, size, 0, 0, cv::INTER_NEAREST);
      cv::resize(normals_world, m.normals_world, size, 0, 0, cv::INTER_NEAREST);
    }
    cv::resize(linear_rgb, m.linear_rgb, size, 0, 0, cv::INTER_AREA);
  }
  return m;
}

void GatherHistory::push(GatherMaps maps) {
  if (!entries_.empty() && seconds_between(entries_.back().t, maps.t) < spacing_s_) return;
  entries_.push_back(std::move(maps));
  const TimePoint newest = entries_.back().t;
  while (entries_.size() > capacity_ || seconds_between(entries_.front().t, newest) > max_age_s_)
    entries_.pop_front();
}

const GatherMaps* GatherHistory::find(std::int64_t index, TimePoint t, double tolerance_s) const {
  const GatherMaps* best = nullptr;
  double best_dt = tolerance_s;
  for (const auto& e : entries_) {
    if (e.index == index) return &e;
    const double dt = std::abs(seconds_between(e.t, t));
    if (dt <= best_dt) {
      best_dt = dt;
      best = &e;
    }
  }
  return best;
}

}  // namespace probeless
