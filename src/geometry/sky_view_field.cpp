// Dense V_sky: marched on a coarse grid of the full-resolution depth map and
// upsampled edge-aware (joint bilateral on depth and normal), with a direct
// march wherever no grid neighbour lies on the same surface; kept up to date
// per pixel (sky_view_field.hpp).
#include "sky_view_field.hpp"

#include "probeless/error.hpp"

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>

namespace probeless::hemisphere {

namespace {

bool finite3(const cv::Vec3f& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

// Weight of grid node g for pixel p: alike surfaces only. V_sky is smooth along
// one surface but jumps across creases (normal) and silhouettes (depth), so
// nodes whose normal differs by more than ~18 deg or whose depth differs by more
// than 3 % (+2 cm) get no weight; inside those bounds the weight falls smoothly.
float similarity(float z, const cv::Vec3f& n, float zg, const cv::Vec3f& ng) {
  const float c = n.dot(ng);
  if (!(c > 0.95f)) return 0.0f;
  const float tol = 0.03f * z + 0.02f;
  const float e = (z - zg) / tol;
  if (!(std::abs(e) < 1.0f)) return 0.0f;
  return (1.0f - e * e) * (c - 0.95f) / 0.05f + 1e-6f;
}

// Both NaN, or equal.
bool same_value(float a, float b) { return a == b || (std::isnan(a) && std::isnan(b)); }

}  // namespace

SkyViewField::SkyViewField(const CameraIntrinsics& camera, const Pose& pose, const VskyConfig& config,
                           bool track)
    : camera_(camera),
      pose_(pose),
      config_(config),
      track_(track),
      stride_(std::max(1, config.dense_stride)) {}

void SkyViewField::size_to(cv::Size map) {
  size_ = map;
  // Grid nodes at (gx s, gy s), the last row/column clamped onto the border.
  gw_ = (map.width - 1 + stride_ - 1) / stride_ + 1;
  gh_ = (map.height - 1 + stride_ - 1) / stride_ + 1;
  grid_.create(gh_, gw_, CV_32F);
  vsky_ = cv::Mat(map, CV_32F);  // a new map: the one handed out before stays as it was
  fallbacks_.assign(static_cast<std::size_t>(map.height), RowFallbacks{});
  if (track_) {
    tiles_ = TileGrid(map);
    node_reads_.assign(static_cast<std::size_t>(gw_) * gh_ * tiles_.words(), 0);
  }
}

std::uint64_t* SkyViewField::node_reads(int gx, int gy) {
  if (!track_) return nullptr;
  return &node_reads_[(static_cast<std::size_t>(gy) * gw_ + gx) * tiles_.words()];
}

float SkyViewField::march(const Maps& maps, int x, int y, std::uint64_t* reads) const {
  static const cv::Mat no_rgb;
  const cv::Vec3f no_fill(NAN, NAN, NAN);
  return maps.marcher
      .sample(x, y, maps.normals.ptr<cv::Vec3f>(y)[x], no_rgb, no_fill, reads ? &tiles_ : nullptr, reads)
      .vsky;
}

// The pixel's value from the four nodes around it; `marched` when none is
// alike and the pixel was marched itself (the caller marches it, to record).
float SkyViewField::blend(const Maps& maps, int x, int y, bool& marched) const {
  marched = false;
  if (stride_ == 1) return grid_.ptr<float>(y)[x];
  const float z = maps.depth.ptr<float>(y)[x];
  const cv::Vec3f n = maps.normals.ptr<cv::Vec3f>(y)[x];
  if (!(std::isfinite(z) && z > 0) || !finite3(n)) return NAN;
  const int s = stride_;
  const int gy0 = std::min(y / s, gh_ - 1), gy1 = std::min(gy0 + 1, gh_ - 1);
  const int y0 = node_y(gy0), y1 = node_y(gy1);
  const float fy = y1 > y0 ? static_cast<float>(y - y0) / static_cast<float>(y1 - y0) : 0.0f;
  const int gx0 = std::min(x / s, gw_ - 1), gx1 = std::min(gx0 + 1, gw_ - 1);
  const int x0 = node_x(gx0), x1 = node_x(gx1);
  const float fx = x1 > x0 ? static_cast<float>(x - x0) / static_cast<float>(x1 - x0) : 0.0f;
  float sum = 0, wsum = 0;
  const int gxs[2] = {gx0, gx1}, gys[2] = {gy0, gy1};
  const float wx[2] = {1 - fx, fx}, wy[2] = {1 - fy, fy};
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const float wb = wx[i] * wy[j];
      if (wb <= 0 && !(i == 0 && j == 0)) continue;
      const float v = grid_.ptr<float>(gys[j])[gxs[i]];
      if (!std::isfinite(v)) continue;
      const int px = node_x(gxs[i]), py = node_y(gys[j]);
      const float w =
          (wb + 1e-4f) * similarity(z, n, maps.depth.ptr<float>(py)[px], maps.normals.ptr<cv::Vec3f>(py)[px]);
      sum += w * v;
      wsum += w;
    }
  if (wsum > 0) return sum / wsum;
  marched = true;
  return NAN;
}

void SkyViewField::march_nodes(const Maps& maps, const std::vector<int>& nodes) {
  const int words = track_ ? tiles_.words() : 0;
  cv::parallel_for_(cv::Range(0, static_cast<int>(nodes.size())), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) {
      const int gx = nodes[static_cast<std::size_t>(i)] % gw_, gy = nodes[static_cast<std::size_t>(i)] / gw_;
      std::uint64_t* reads = node_reads(gx, gy);
      if (reads) std::fill(reads, reads + words, 0);
      grid_.ptr<float>(gy)[gx] = march(maps, node_x(gx), node_y(gy), reads);
    }
  });
}

// Computes again the pixels of row y where redo is set (every pixel when
// redo is null), keeping the row's other fallbacks.
void SkyViewField::redo_row(const Maps& maps, int y, const uchar* redo, FieldUpdate& counts) {
  const int words = track_ ? tiles_.words() : 0;
  RowFallbacks& old = fallbacks_[static_cast<std::size_t>(y)];
  RowFallbacks row;
  std::size_t k = 0;  // next old fallback
  float* out = vsky_.ptr<float>(y);
  std::vector<std::uint64_t> reads(static_cast<std::size_t>(words));
  for (int x = 0; x < size_.width; ++x) {
    const bool at_old = k < old.xs.size() && old.xs[k] == x;
    if (redo && !redo[x]) {
      if (at_old) {
        row.xs.push_back(x);
        row.reads.insert(row.reads.end(), old.reads.begin() + static_cast<std::ptrdiff_t>(k * words),
                         old.reads.begin() + static_cast<std::ptrdiff_t>((k + 1) * words));
      }
    } else {
      ++counts.pixels;
      bool marched = false;
      out[x] = blend(maps, x, y, marched);
      if (marched) {
        ++counts.fallbacks;
        std::fill(reads.begin(), reads.end(), 0);
        out[x] = march(maps, x, y, track_ ? reads.data() : nullptr);
        row.xs.push_back(x);
        row.reads.insert(row.reads.end(), reads.begin(), reads.end());
      }
    }
    if (at_old) ++k;
  }
  old = std::move(row);
}

FieldUpdate SkyViewField::compute(const cv::Mat& depth, const cv::Mat& normals_world) {
  check_inputs("sky_view_factor", depth, normals_world, camera_, config_);
  size_to(depth.size());
  const Maps maps{depth, normals_world, Marcher(depth, camera_, pose_, config_)};
  std::vector<int> all(static_cast<std::size_t>(gw_) * gh_);
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  march_nodes(maps, all);
  FieldUpdate counts;
  counts.nodes = all.size();
  redo_rows(maps, cv::Mat(), counts);
  return counts;
}

// Every row through redo_row, in parallel (every pixel when redo is empty).
void SkyViewField::redo_rows(const Maps& maps, const cv::Mat& redo, FieldUpdate& counts) {
  std::mutex counts_mutex;
  cv::parallel_for_(cv::Range(0, size_.height), [&](const cv::Range& rows) {
    FieldUpdate part;
    for (int y = rows.start; y < rows.end; ++y)
      redo_row(maps, y, redo.empty() ? nullptr : redo.ptr<uchar>(y), part);
    std::lock_guard lock(counts_mutex);
    counts.pixels += part.pixels;
    counts.fallbacks += part.fallbacks;
  });
}

cv::Mat SkyViewField::pixels_to_redo(const cv::Mat& depth_changed, const cv::Mat& normal_changed,
                                     const std::vector<int>& changed_nodes,
                                     const std::vector<std::uint64_t>& changed_tiles) const {
  cv::Mat redo = depth_changed | normal_changed;
  // The pixels that blend a changed node: those whose first or second node
  // along x (and along y) it is.
  const int s = stride_;
  for (const int g : changed_nodes) {
    const int gx = g % gw_, gy = g / gw_;
    const int xa = std::max(0, (gx - 1) * s),
              xb = gx == gw_ - 1 ? size_.width : std::min(size_.width, (gx + 1) * s);
    const int ya = std::max(0, (gy - 1) * s),
              yb = gy == gh_ - 1 ? size_.height : std::min(size_.height, (gy + 1) * s);
    redo(cv::Rect(xa, ya, xb - xa, yb - ya)).setTo(1);
  }
  const int words = tiles_.words();
  for (int y = 0; y < size_.height; ++y) {
    const RowFallbacks& row = fallbacks_[static_cast<std::size_t>(y)];
    uchar* r = redo.ptr<uchar>(y);
    for (std::size_t k = 0; k < row.xs.size(); ++k)
      if (overlap(&row.reads[k * words], changed_tiles.data(), words)) r[row.xs[k]] = 1;
  }
  return redo;
}

FieldUpdate SkyViewField::update(const cv::Mat& depth, const cv::Mat& normals_world,
                                 const cv::Mat& depth_changed, const cv::Mat& normal_changed) {
  if (!track_) throw std::logic_error("SkyViewField::update needs a tracking field");
  check_inputs("sky_view_factor", depth, normals_world, camera_, config_);
  if (depth.size() != size_ || depth_changed.size() != size_ || normal_changed.size() != size_ ||
      depth_changed.type() != CV_8UC1 || normal_changed.type() != CV_8UC1)
    throw InputError("SkyViewField::update", 0, "maps and masks must be of the computed field's size");
  const Maps maps{depth, normals_world, Marcher(depth, camera_, pose_, config_)};
  // A new map, not an edit of the old one: a reader of vsky() keeps the values
  // it was handed while this update runs.
  vsky_ = vsky_.clone();
  const int words = tiles_.words();
  std::vector<std::uint64_t> changed_tiles(static_cast<std::size_t>(words), 0);
  for (int y = 0; y < size_.height; ++y) {
    const uchar* r = depth_changed.ptr<uchar>(y);
    for (int x = 0; x < size_.width; ++x)
      if (r[x]) tiles_.set(changed_tiles.data(), x, y);
  }
  // Nodes whose own depth or normal changed, or whose rays read a changed tile.
  std::vector<int> dirty, own;
  for (int gy = 0; gy < gh_; ++gy)
    for (int gx = 0; gx < gw_; ++gx) {
      const int x = node_x(gx), y = node_y(gy);
      const bool self = depth_changed.ptr<uchar>(y)[x] || normal_changed.ptr<uchar>(y)[x];
      if (self || overlap(node_reads(gx, gy), changed_tiles.data(), words)) {
        dirty.push_back(gy * gw_ + gx);
        if (self) own.push_back(gy * gw_ + gx);
      }
    }
  std::vector<float> before(dirty.size());
  for (std::size_t i = 0; i < dirty.size(); ++i) before[i] = grid_.ptr<float>(dirty[i] / gw_)[dirty[i] % gw_];
  march_nodes(maps, dirty);
  // A node changed for its blends when its value, depth or normal did.
  std::vector<int> changed_nodes = own;
  for (std::size_t i = 0; i < dirty.size(); ++i)
    if (!same_value(before[i], grid_.ptr<float>(dirty[i] / gw_)[dirty[i] % gw_]))
      changed_nodes.push_back(dirty[i]);
  const cv::Mat redo = pixels_to_redo(depth_changed, normal_changed, changed_nodes, changed_tiles);
  FieldUpdate counts;
  counts.nodes = dirty.size();
  redo_rows(maps, redo, counts);
  return counts;
}

}  // namespace probeless::hemisphere
