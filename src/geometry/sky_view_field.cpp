// Dense V_sky: marched on a coarse grid of the full-resolution depth map and
// upsampled edge-aware (joint bilateral on depth and normal), with a direct
// march wherever no grid neighbour lies on the same surface; kept up to date
// per node ray and per pixel (sky_view_field.hpp).
#include "sky_view_field.hpp"

#include "probeless/error.hpp"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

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
      fx_(static_cast<float>(camera.fx)),
      fy_(static_cast<float>(camera.fy)),
      cx_(static_cast<float>(camera.cx)),
      cy_(static_cast<float>(camera.cy)),
      R_cw_(cv::Matx33f(pose.R_world_from_camera).t()),
      local_dirs_(cosine_directions(std::max(1, config.directions))),
      track_(track),
      stride_(std::max(1, config.dense_stride)),
      directions_(static_cast<int>(local_dirs_.size())) {
  const int steps = std::max(1, config.steps);
  const float t0 = std::max(1e-3f, config.min_distance_m), t1 = std::max(t0, config.max_distance_m);
  for (int k = 0; k < steps; ++k)
    t_.push_back(steps == 1 ? t0
                            : t0 * std::pow(t1 / t0, static_cast<float>(k) / static_cast<float>(steps - 1)));
}

void SkyViewField::size_to(cv::Size map) {
  size_ = map;
  // Grid nodes at (gx s, gy s), the last row/column clamped onto the border.
  gw_ = (map.width - 1 + stride_ - 1) / stride_ + 1;
  gh_ = (map.height - 1 + stride_ - 1) / stride_ + 1;
  grid_.create(gh_, gw_, CV_32F);
  vsky_ = cv::Mat(map, CV_32F);  // a new map: the one handed out before stays as it was
  fallbacks_.assign(static_cast<std::size_t>(map.height), RowFallbacks{});
  if (track_) {
    cell_shift_ = 0;
    while (static_cast<long>((map.width + (1 << cell_shift_) - 1) >> cell_shift_) *
               ((map.height + (1 << cell_shift_) - 1) >> cell_shift_) >
           0x7FFF)
      ++cell_shift_;
    rays_.assign(static_cast<std::size_t>(gw_) * gh_ * directions_, kNothingRead);
    rays_.shrink_to_fit();
  }
}

float SkyViewField::march(const Maps& maps, int x, int y) const {
  static const cv::Mat no_rgb;
  const cv::Vec3f no_fill(NAN, NAN, NAN);
  return maps.marcher.sample(x, y, maps.normals.ptr<cv::Vec3f>(y)[x], no_rgb, no_fill).vsky;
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

// The rays of the node at (x, y), as Marcher::sample builds them, and V_open
// of the world normal.
struct SkyViewField::NodeRays : hemisphere::PointRays {
  double v_open = 0;

  NodeRays(const SkyViewField& f, const Maps& maps, int x, int y)
      : PointRays(x, y, maps.depth.ptr<float>(y)[x], maps.normals.ptr<cv::Vec3f>(y)[x], f.fx_, f.fy_, f.cx_,
                  f.cy_, f.R_cw_, f.config_.start_offset_m) {
    if (valid) v_open = (1.0 + std::clamp(static_cast<double>(n[2]), -1.0, 1.0)) / 2.0;
  }
};

// Where an update's changed depth pixels lie: the pixels (grown by 3 px
// when the march reads the depth noise, a 7x7 function of the depth), and
// per RayRecord cell whether it holds one, summed for box queries.
class SkyViewField::ChangedCells {
 public:
  ChangedCells(const cv::Mat& depth_changed, int shift, bool noise) : shift_(shift) {
    if (noise)
      cv::dilate(depth_changed, pixels_, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(7, 7)));
    else
      pixels_ = depth_changed;
    const int c = 1 << shift;
    cols_ = (pixels_.cols + c - 1) >> shift;
    cv::Mat any = cv::Mat::zeros((pixels_.rows + c - 1) >> shift, cols_, CV_8U);
    for (int y = 0; y < pixels_.rows; ++y) {
      const uchar* r = pixels_.ptr<uchar>(y);
      for (int x = 0; x < pixels_.cols; ++x)
        if (r[x]) any.ptr<uchar>(y >> shift)[x >> shift] = 1;
    }
    cv::integral(any, sum_, CV_32S);
  }
  bool pixel(int u, int v) const { return pixels_.ptr<uchar>(v)[u] != 0; }
  int cell(int u, int v) const { return (v >> shift_) * cols_ + (u >> shift_); }
  // Whether a cell of the box spanned by cells a and b holds a changed pixel.
  bool any_between(int a, int b) const {
    const int x0 = std::min(a % cols_, b % cols_), x1 = std::max(a % cols_, b % cols_) + 1;
    const int y0 = std::min(a / cols_, b / cols_), y1 = std::max(a / cols_, b / cols_) + 1;
    return sum_.ptr<int>(y1)[x1] - sum_.ptr<int>(y0)[x1] - sum_.ptr<int>(y1)[x0] + sum_.ptr<int>(y0)[x0] > 0;
  }

 private:
  int shift_, cols_ = 0;
  cv::Mat pixels_, sum_;
};

// Whether the ray along d from the node, whose last march left record rec,
// read a changed pixel: its steps projected as the march projects them, up
// to where the march stopped. An open ray read every step until one failed
// to project; a hit ray every step until the first one in its record's cell,
// and after it only pixels of that cell (the projected ray is a straight
// line, the cell convex). The box of cells from the first step's to the
// record's holds every pixel read (rounding is monotone): a box without a
// changed pixel ends the test at once.
bool SkyViewField::read_change(const NodeRays& node, const cv::Vec3f& d, RayRecord rec,
                               const ChangedCells& changed) const {
  const bool open = (rec & kOpenBit) != 0;
  const int end = rec & 0x7FFF;
  float uf = 0, vf = 0;
  bool first = true;
  for (const float tk : t_) {
    if (!project_step(node.o, d, tk, fx_, fy_, cx_, cy_, size_, uf, vf)) return false;
    const int u = static_cast<int>(uf + 0.5f), v = static_cast<int>(vf + 0.5f);
    const int cell = changed.cell(u, v);
    if (first && !changed.any_between(cell, end)) return false;
    first = false;
    if (changed.pixel(u, v)) return true;
    if (!open && cell == end) return changed.any_between(end, end);
  }
  return false;
}

// V_sky at (x, y) from its above-horizon rays, as Marcher::sample gives it.
// With records, each ray's record is kept there; with `changed` too, only
// the rays whose record may have read a changed pixel are marched (the
// others keep their record).
float SkyViewField::march_rays(const Maps& maps, int x, int y, RayRecord* records,
                               const ChangedCells* changed, RayCounts& counts) const {
  const NodeRays node(*this, maps, x, y);
  if (!node.valid) {
    if (records) std::fill(records, records + directions_, kNothingRead);
    return NAN;
  }
  const int cell_cols = (size_.width + (1 << cell_shift_) - 1) >> cell_shift_;
  int n_sky = 0, n_open = 0;
  for (int i = 0; i < directions_; ++i) {
    const cv::Vec3f& l = local_dirs_[static_cast<std::size_t>(i)];
    if (!(node.up(l) > 0)) {
      if (records) records[i] = kNothingRead;
      continue;
    }
    ++n_sky;
    ++counts.sky;
    const cv::Vec3f d = node.direction(l);
    RayRecord rec = records ? records[i] : kNothingRead;
    if (changed) {
      // A ray that read nothing stays open.
      if (rec == kNothingRead || !read_change(node, d, rec, *changed)) {
        n_open += rec == kNothingRead || (rec & kOpenBit);
        continue;
      }
    }
    ++counts.marched;
    const RayEnd end = maps.marcher.march(node.o, d);
    if (!records) {
      n_open += !end.hit;
    } else if (end.hit) {
      rec = static_cast<RayRecord>((end.y >> cell_shift_) * cell_cols + (end.x >> cell_shift_));
    } else {
      ++n_open;
      // The last pixel read: the march stops where the projection first fails.
      int lu = -1, lv = -1;
      float uf = 0, vf = 0;
      for (const float tk : t_) {
        if (!project_step(node.o, d, tk, fx_, fy_, cx_, cy_, size_, uf, vf)) break;
        lu = static_cast<int>(uf + 0.5f);
        lv = static_cast<int>(vf + 0.5f);
      }
      rec = lu < 0
                ? kNothingRead
                : static_cast<RayRecord>(kOpenBit | ((lv >> cell_shift_) * cell_cols + (lu >> cell_shift_)));
    }
    if (records) records[i] = rec;
  }
  const double sky_share = n_sky > 0 ? static_cast<double>(n_open) / n_sky : 1.0;
  return static_cast<float>(node.v_open * sky_share);
}

void SkyViewField::march_nodes(const Maps& maps, FieldUpdate& counts) {
  std::mutex counts_mutex;
  cv::parallel_for_(cv::Range(0, gw_ * gh_), [&](const cv::Range& r) {
    RayCounts rays;
    for (int g = r.start; g < r.end; ++g) {
      const int gx = g % gw_, gy = g / gw_;
      grid_.ptr<float>(gy)[gx] = track_
                                     ? march_rays(maps, node_x(gx), node_y(gy), node_rays(g), nullptr, rays)
                                     : march(maps, node_x(gx), node_y(gy));
    }
    std::lock_guard lock(counts_mutex);
    counts.rays += rays.marched;
    counts.node_rays += rays.sky;
  });
  counts.nodes = static_cast<std::size_t>(gw_) * gh_;
}

// Computes again the pixels of row y where redo is set (every pixel when
// redo is null). A pixel that is (still) a fallback keeps its rays' records
// when its own depth and normal stayed (`own` clear, an update's `changed`
// given): its value is a function of those and of the depth its rays read, so
// only the rays that read a changed pixel are marched again. A fallback
// outside redo stays one (its maps and its nodes' are unchanged).
void SkyViewField::redo_row(const Maps& maps, int y, const uchar* redo, const uchar* own,
                            const ChangedCells* changed, FieldUpdate& counts) {
  const std::size_t dirs = track_ ? static_cast<std::size_t>(directions_) : 0;
  RowFallbacks& old = fallbacks_[static_cast<std::size_t>(y)];
  RowFallbacks row;
  std::size_t k = 0;  // next old fallback
  float* out = vsky_.ptr<float>(y);
  for (int x = 0; x < size_.width; ++x) {
    const bool at_old = k < old.xs.size() && old.xs[k] == x;
    const std::size_t old_k = k;
    if (at_old) ++k;
    const bool again = !redo || redo[x];
    if (again) {
      ++counts.pixels;
      bool marched = false;
      out[x] = blend(maps, x, y, marched);
      if (!marched) continue;
    } else if (!at_old) {
      continue;
    }
    ++counts.fallbacks;
    row.xs.push_back(x);
    if (!track_) {
      out[x] = march(maps, x, y);
      continue;
    }
    const bool keep = at_old && changed && !(own && own[x]);
    if (keep)
      row.rays.insert(row.rays.end(), old.rays.begin() + static_cast<std::ptrdiff_t>(old_k * dirs),
                      old.rays.begin() + static_cast<std::ptrdiff_t>((old_k + 1) * dirs));
    else
      row.rays.insert(row.rays.end(), dirs, kNothingRead);
    RayCounts rays;
    out[x] = march_rays(maps, x, y, &row.rays[row.rays.size() - dirs], keep ? changed : nullptr, rays);
    counts.pixels += !again && rays.marched > 0;
    counts.fallback_rays += rays.marched;
    counts.fallback_sky_rays += rays.sky;
  }
  old = std::move(row);
}

FieldUpdate SkyViewField::compute(const cv::Mat& depth, const cv::Mat& normals_world) {
  check_inputs("sky_view_factor", depth, normals_world, camera_, config_);
  size_to(depth.size());
  const Maps maps{depth, normals_world, Marcher(depth, camera_, pose_, config_)};
  FieldUpdate counts;
  march_nodes(maps, counts);
  redo_rows(maps, cv::Mat(), cv::Mat(), nullptr, counts);
  return counts;
}

// Every row through redo_row, in parallel (every pixel when redo is empty).
void SkyViewField::redo_rows(const Maps& maps, const cv::Mat& redo, const cv::Mat& own,
                             const ChangedCells* changed, FieldUpdate& counts) {
  std::mutex counts_mutex;
  cv::parallel_for_(cv::Range(0, size_.height), [&](const cv::Range& rows) {
    FieldUpdate part;
    for (int y = rows.start; y < rows.end; ++y)
      redo_row(maps, y, redo.empty() ? nullptr : redo.ptr<uchar>(y),
               own.empty() ? nullptr : own.ptr<uchar>(y), changed, part);
    std::lock_guard lock(counts_mutex);
    counts.pixels += part.pixels;
    counts.fallbacks += part.fallbacks;
    counts.fallback_rays += part.fallback_rays;
    counts.fallback_sky_rays += part.fallback_sky_rays;
  });
}

cv::Mat SkyViewField::pixels_to_redo(const cv::Mat& own_changed,
                                     const std::vector<int>& changed_nodes) const {
  cv::Mat redo = own_changed.clone();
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
  return redo;
}

// Marches again the rays that may have read a changed depth pixel (all rays
// of a node whose own depth or normal changed); `changed_nodes` gets the
// nodes whose value, depth or normal changed (their blends change).
void SkyViewField::update_nodes(const Maps& maps, const cv::Mat& own_changed, const ChangedCells& cells,
                                std::vector<int>& changed_nodes, FieldUpdate& counts) {
  std::mutex counts_mutex;
  cv::parallel_for_(cv::Range(0, gh_), [&](const cv::Range& rows) {
    std::vector<int> part;
    std::size_t nodes = 0, own = 0, rays = 0, sky_rays = 0;
    for (int gy = rows.start; gy < rows.end; ++gy)
      for (int gx = 0; gx < gw_; ++gx) {
        const int x = node_x(gx), y = node_y(gy), g = gy * gw_ + gx;
        const bool self = own_changed.ptr<uchar>(y)[x] != 0;
        float& value = grid_.ptr<float>(gy)[gx];
        const float before = value;
        RayCounts ray_counts;
        value = march_rays(maps, x, y, node_rays(g), self ? nullptr : &cells, ray_counts);
        nodes += ray_counts.marched > 0;
        own += self && ray_counts.marched > 0;
        rays += ray_counts.marched;
        sky_rays += ray_counts.sky;
        if (self || !same_value(before, value)) part.push_back(g);
      }
    std::lock_guard lock(counts_mutex);
    changed_nodes.insert(changed_nodes.end(), part.begin(), part.end());
    counts.nodes += nodes;
    counts.own += own;
    counts.rays += rays;
    counts.node_rays += sky_rays;
  });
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
  const cv::Mat own = depth_changed | normal_changed;  // where a value's own maps changed
  const ChangedCells cells(depth_changed, cell_shift_, config_.noise_sigmas > 0);
  FieldUpdate counts;
  std::vector<int> changed_nodes;
  update_nodes(maps, own, cells, changed_nodes, counts);
  redo_rows(maps, pixels_to_redo(own, changed_nodes), own, &cells, counts);
  return counts;
}

}  // namespace probeless::hemisphere
