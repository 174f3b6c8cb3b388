// Normals from local plane fits in inverse depth (see geometry.hpp).
//
// A plane n.X = c seen by a pinhole camera has inverse depth affine in the
// pixel: 1/z = (n_x (u-cx)/fx + n_y (v-cy)/fy + n_z) / c. With w = k/z (k =
// fx*baseline, i.e. w is disparity in pixels, where stereo noise is roughly
// uniform) a least-squares fit w = a (u-cx) + b (v-cy) + g over a window gives
// the camera normal n ~ -(a fx, b fy, g), the sign making it face the camera.
//
// Speed: the fit needs ten sums over the window's valid pixels (1, u, v, uu,
// uv, vv, w, uw, vw, ww). They are accumulated once per cell of cell x cell
// pixels and integrated over the cell grid, so a fit over any block of cells
// costs O(1) and is the exact full-resolution least-squares fit over those
// pixels. Planes are chosen per cell; each pixel then takes, among the planes
// of the 2x2 cells nearest to it, the one that predicts its own w best (an
// edge-aware upsampling: a pixel next to an outline takes its own side's plane).
//
// Window choice per cell (largest scale first): the centred window and the
// four windows that have the cell at a corner; the one with the lowest RMS
// residual wins if that residual is small enough, else the scale halves. A
// window across a depth jump or a crease has a large residual, and for a
// straight outline through the cell one corner window lies wholly on each
// side, so the cell gets its own side's plane instead of a blend.
#include "probeless/error.hpp"
#include "probeless/geometry.hpp"

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace probeless {

namespace {

constexpr int kMoments = 10;  // 1, u, v, uu, uv, vv, w, uw, vw, ww
using Moments = std::array<double, kMoments>;

// Disparity-like inverse depth: w = k / z, NaN where there is no depth.
void inverse_depth(const cv::Mat& depth, double k, cv::Mat& w) {
  w.create(depth.size(), CV_32F);
  const float kf = static_cast<float>(k);
  const float inf = std::numeric_limits<float>::infinity();
  const cv::v_float32 vk = cv::vx_setall_f32(kf), vzero = cv::vx_setzero_f32(), vinf = cv::vx_setall_f32(inf),
                      vnan = cv::vx_setall_f32(NAN);
  const int lanes = cv::v_float32::nlanes;
  for (int y = 0; y < depth.rows; ++y) {
    const float* z = depth.ptr<float>(y);
    float* o = w.ptr<float>(y);
    int x = 0;
    // The same IEEE division as the tail's, a row of lanes at a time.
    for (; x + lanes <= depth.cols; x += lanes) {
      const cv::v_float32 v = vk / cv::vx_load(z + x);
      cv::v_store(o + x, cv::v_select((v > vzero) & (v < vinf), v, vnan));
    }
    for (; x < depth.cols; ++x) {
      const float v = kf / z[x];  // NaN stays NaN, 0 gives Inf, negative stays negative
      o[x] = v > 0 && v < inf ? v : NAN;
    }
  }
}

// Integral over the cell grid of the per-cell moment sums:
// (rows+1) x (cols+1) x kMoments doubles, row-major; and each cell's count of
// pixels with depth (the integral's own count, exact: whole numbers).
struct CellIntegral {
  int cols = 0, rows = 0;  // cells
  std::vector<double> I;
  std::vector<int> pixels;  // per cell, row-major
  const double* at(int cy, int cx) const {
    return &I[(static_cast<std::size_t>(cy) * (cols + 1) + cx) * kMoments];
  }
  bool has_pixels(int c) const { return pixels[static_cast<std::size_t>(c)] > 0; }
};

// The ten moment sums of one cell, pixel row by pixel row and along each row
// in column order (the order fixes the rounding of the double sums). A pixel
// without depth adds +0 to every sum, so the sums are those of the pixels
// with depth, without a branch per pixel.
void cell_moments(const cv::Mat& w, int x0, int x1, int y0, int y1, double cx, double cy, double* o) {
  double acc[kMoments] = {};
  for (int y = y0; y < y1; ++y) {
    const float* r = w.ptr<float>(y);
    const double v = y - cy;
    // Sums relative to the cell's first column keep the inner loop in float-friendly form.
    double n = 0, su = 0, suu = 0, sw = 0, suw = 0, sww = 0;
    for (int x = x0; x < x1; ++x) {
      const double d = r[x];
      const bool valid = d == d;  // inverse_depth leaves NaN where there is no depth, else finite
      const double u = valid ? x - cx : 0.0, dv = valid ? d : 0.0;
      n += valid ? 1.0 : 0.0;
      su += u;
      suu += u * u;
      sw += dv;
      suw += u * dv;
      sww += dv * dv;
    }
    acc[0] += n;
    acc[1] += su;
    acc[2] += n * v;
    acc[3] += suu;
    acc[4] += su * v;
    acc[5] += n * v * v;
    acc[6] += sw;
    acc[7] += suw;
    acc[8] += sw * v;
    acc[9] += sww;
  }
  std::copy(acc, acc + kMoments, o);
}

// cell_moments of two cells side by side, each full (cell x cell pixels),
// starting at columns xa and xb: lane 0 sums the first, lane 1 the second,
// each lane the same double operations in the same order as cell_moments'
// (IEEE double lanes, no fused multiply-add), so the same bits.
void cell_moments_x2(const cv::Mat& w, int xa, int xb, int cell, int y0, int y1, double cx, double cy,
                     double* oa, double* ob) {
  using V = cv::v_float64x2;
  const V zero = cv::v_setzero_f64(), one = cv::v_setall_f64(1.0), vcx = cv::v_setall_f64(cx);
  V acc[kMoments];
  for (V& a : acc) a = zero;
  for (int y = y0; y < y1; ++y) {
    const float* r = w.ptr<float>(y);
    const V v = cv::v_setall_f64(y - cy);
    V n = zero, su = zero, suu = zero, sw = zero, suw = zero, sww = zero;
    for (int i = 0; i < cell; ++i) {
      const V d(static_cast<double>(r[xa + i]), static_cast<double>(r[xb + i]));
      const V valid = d == d;
      const V u = cv::v_select(valid, V(xa + i, xb + i) - vcx, zero), dv = cv::v_select(valid, d, zero);
      n = n + cv::v_select(valid, one, zero);
      su = su + u;
      suu = suu + u * u;
      sw = sw + dv;
      suw = suw + u * dv;
      sww = sww + dv * dv;
    }
    const V sums[kMoments] = {n, su, n * v, suu, su * v, n * v * v, sw, suw, sw * v, sww};
    for (int k = 0; k < kMoments; ++k) acc[k] = acc[k] + sums[k];
  }
  for (int k = 0; k < kMoments; ++k) {
    double lanes[2];
    cv::v_store(lanes, acc[k]);
    oa[k] = lanes[0];
    ob[k] = lanes[1];
  }
}

// The moment sums of the cells of grid row gy into out (kMoments per cell),
// and their pixel counts: full cells two at a time, the rest one by one.
void cell_row_moments(const cv::Mat& w, int cell, int gy, int cols, double cx, double cy, double* out,
                      int* pixels) {
  const int y0 = gy * cell, y1 = std::min(w.rows, (gy + 1) * cell);
  const int full = y1 - y0 == cell ? w.cols / cell : 0;  // cells of cell x cell pixels in this row
  int gx = 0;
  for (; gx + 2 <= full; gx += 2)
    cell_moments_x2(w, gx * cell, (gx + 1) * cell, cell, y0, y1, cx, cy, out + gx * kMoments,
                    out + (gx + 1) * kMoments);
  for (; gx < cols; ++gx)
    cell_moments(w, gx * cell, std::min(w.cols, (gx + 1) * cell), y0, y1, cx, cy, out + gx * kMoments);
  for (gx = 0; gx < cols; ++gx) pixels[gx] = static_cast<int>(out[gx * kMoments]);
}

void cell_integral(const cv::Mat& w, int cell, double cx, double cy, CellIntegral& ci) {
  ci.cols = (w.cols + cell - 1) / cell;
  ci.rows = (w.rows + cell - 1) / cell;
  const int W = ci.cols + 1;
  ci.I.assign(static_cast<std::size_t>(W) * (ci.rows + 1) * kMoments, 0.0);
  ci.pixels.resize(static_cast<std::size_t>(ci.cols) * ci.rows);
  // Per-cell sums (stored at integral position +1,+1), in parallel over cell rows.
  cv::parallel_for_(cv::Range(0, ci.rows), [&](const cv::Range& range) {
    for (int gy = range.start; gy < range.end; ++gy) {
      double* out = &ci.I[(static_cast<std::size_t>(gy + 1) * W + 1) * kMoments];
      cell_row_moments(w, cell, gy, ci.cols, cx, cy, out, &ci.pixels[static_cast<std::size_t>(gy) * ci.cols]);
      // Integrate along the row (each row on its own, while it is in cache): a
      // running sum held in registers, each element the same one addition
      // (cell + prefix of the cells before it) as an in-place prefix sum.
      double running[kMoments] = {};
      for (int gx = 0; gx < ci.cols; ++gx)
        for (int k = 0; k < kMoments; ++k)
          out[gx * kMoments + k] = running[k] = out[gx * kMoments + k] + running[k];
    }
  });
  // Then integrate down the columns.
  for (int gy = 1; gy <= ci.rows; ++gy) {
    double* row = &ci.I[static_cast<std::size_t>(gy) * W * kMoments];
    const double* above = row - static_cast<std::size_t>(W) * kMoments;
    for (int i = 0; i < W * kMoments; ++i) row[i] += above[i];
  }
}

struct Plane {
  float a = NAN, b = NAN, g = NAN;  // w = a (u-cx) + b (v-cy) + g
  cv::Vec3f normal_world{NAN, NAN, NAN};
  bool ok() const { return std::isfinite(g); }
};

struct PlaneFit {
  bool ok = false;
  double a = 0, b = 0, g = 0, rms = 0;
};

// Moment sums over cells [x0, x1) x [y0, y1) of the grid (in range, non-empty).
Moments block_moments(const CellIntegral& ci, int x0, int y0, int x1, int y1) {
  const double *p11 = ci.at(y1, x1), *p01 = ci.at(y0, x1), *p10 = ci.at(y1, x0), *p00 = ci.at(y0, x0);
  Moments s;
  for (int k = 0; k < kMoments; ++k) s[k] = p11[k] - p01[k] - p10[k] + p00[k];
  return s;
}

// Least-squares plane over cells [x0, x1) x [y0, y1) (clipped to the grid).
PlaneFit fit_cells(const CellIntegral& ci, int x0, int y0, int x1, int y1, int min_support) {
  x0 = std::max(0, x0);
  y0 = std::max(0, y0);
  x1 = std::min(ci.cols, x1);
  y1 = std::min(ci.rows, y1);
  PlaneFit f;
  if (x1 <= x0 || y1 <= y0) return f;
  const Moments s = block_moments(ci, x0, y0, x1, y1);
  const double n = s[0];
  if (n < min_support) return f;
  const double mu = s[1] / n, mv = s[2] / n, mw = s[6] / n;
  const double suu = s[3] - n * mu * mu, suv = s[4] - n * mu * mv, svv = s[5] - n * mv * mv;
  const double suw = s[7] - n * mu * mw, svw = s[8] - n * mv * mw, sww = s[9] - n * mw * mw;
  const double det = suu * svv - suv * suv;
  // Degenerate support (all pixels on a line): no plane.
  if (!(det > 1e-6 * std::max(1.0, suu * svv))) return f;
  f.a = (svv * suw - suv * svw) / det;
  f.b = (suu * svw - suv * suw) / det;
  f.g = mw - f.a * mu - f.b * mv;
  f.rms = std::sqrt(std::max(0.0, sww - f.a * suw - f.b * svw) / n);
  f.ok = std::isfinite(f.a) && std::isfinite(f.b) && std::isfinite(f.g) && std::isfinite(f.rms);
  return f;
}

// Median RMS residual over the fitted windows (fitted[i]): the scene's disparity noise
// level (most windows lie on one smooth surface).
double median_rms(const std::vector<PlaneFit>& fits, const std::vector<uchar>& fitted) {
  std::vector<double> r;
  r.reserve(fits.size());
  for (std::size_t i = 0; i < fits.size(); ++i)
    if (fitted[i] && fits[i].ok) r.push_back(fits[i].rms);
  if (r.empty()) return 0.0;
  const auto mid = r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2);
  std::nth_element(r.begin(), mid, r.end());
  return *mid;
}

// A window is accepted when its residual is within this factor of the
// scene's noise level (or max_residual_px, whichever is larger): noisy
// stereo keeps its large windows instead of shrinking to noise-sized ones.
constexpr double noise_factor = 1.5;

// The cell's own residual may exceed the window's accepted RMS by this factor
// (a cell holds few pixels, so its RMS scatters more than the window's).
constexpr double kCellFactor = 1.5;

// RMS of w - (a u + b v + g) over the pixels summarised by s: the squared
// residual expanded into the ten moments (1, u, v, uu, uv, vv, w, uw, vw, ww).
double cell_rms(const Moments& s, const PlaneFit& f) {
  if (!(s[0] > 0)) return 0.0;
  const double a = f.a, b = f.b, g = f.g;
  const double ss = s[9] - 2 * (a * s[7] + b * s[8] + g * s[6]) + a * a * s[3] + 2 * a * b * s[4] +
                    b * b * s[5] + 2 * a * g * s[1] + 2 * b * g * s[2] + g * g * s[0];
  return std::sqrt(std::max(0.0, ss) / s[0]);
}

struct CellChoice {
  std::vector<PlaneFit> chosen, centred;
  std::vector<int> open, still_open;  // cells to give a plane, and those still without one
  std::vector<uchar> need;
};

// The centre and the four diagonal partners at distance r of a cell: the
// centred windows whose fits serve as its five candidate windows.
constexpr int kOffsets[5][2] = {{0, 0}, {-1, -1}, {1, -1}, {-1, 1}, {1, 1}};

// Centred fits of radius r at every cell that is an open cell's candidate.
void fit_candidates(const CellIntegral& ci, int r, int min_support, CellChoice& ws) {
  const int cols = ci.cols, rows = ci.rows;
  std::fill(ws.need.begin(), ws.need.end(), uchar{0});
  for (const int c : ws.open)
    for (const auto& o : kOffsets) {
      const int gx = c % cols + o[0] * r, gy = c / cols + o[1] * r;
      if (gx >= 0 && gx < cols && gy >= 0 && gy < rows) ws.need[static_cast<std::size_t>(gy) * cols + gx] = 1;
    }
  cv::parallel_for_(cv::Range(0, rows), [&](const cv::Range& range) {
    for (int gy = range.start; gy < range.end; ++gy)
      for (int gx = 0; gx < cols; ++gx) {
        const std::size_t i = static_cast<std::size_t>(gy) * cols + gx;
        if (ws.need[i]) ws.centred[i] = fit_cells(ci, gx - r, gy - r, gx + r + 1, gy + r + 1, min_support);
      }
  });
}

// The accepted residual: max_residual_px, or the noise level of the whole map
// (the median residual of the largest windows around every cell with pixels)
// times noise_factor. Leaves those largest-scale fits in ws.centred.
double noise_level(const CellIntegral& ci, int r_max, double max_residual, int min_support, CellChoice& ws) {
  const std::size_t cells = static_cast<std::size_t>(ci.cols) * ci.rows;
  ws.centred.resize(cells);  // only the fitted ones (ws.need) are read, so no reset
  ws.need.resize(cells);
  ws.open.clear();
  for (int gy = 0; gy < ci.rows; ++gy)
    for (int gx = 0; gx < ci.cols; ++gx)
      if (ci.has_pixels(gy * ci.cols + gx)) ws.open.push_back(gy * ci.cols + gx);
  fit_candidates(ci, r_max, min_support, ws);
  return std::max(max_residual, noise_factor * median_rms(ws.centred, ws.need));
}

// The best of cell c's five candidate windows at scale r that is accepted
// (RMS within max_rms) and also fits the cell itself, or null. Skipping the
// candidates above max_rms before the cell test chooses what choosing among
// all and rejecting a best above max_rms did (the lowest RMS among the
// candidates that fit the cell is within max_rms exactly when one of them is,
// and then it is the first lowest of both sets), without their cell test.
const PlaneFit* best_candidate(const CellIntegral& ci, const CellChoice& ws, int c, int r, double max_rms) {
  const int cols = ci.cols, rows = ci.rows;
  const PlaneFit* best = nullptr;
  Moments own;
  bool have_own = false;
  for (const auto& o : kOffsets) {
    const int gx = c % cols + o[0] * r, gy = c / cols + o[1] * r;
    if (gx < 0 || gx >= cols || gy < 0 || gy >= rows) continue;
    const PlaneFit& f = ws.centred[static_cast<std::size_t>(gy) * cols + gx];
    if (!f.ok || !(f.rms <= max_rms) || (best && !(f.rms < best->rms))) continue;
    if (!have_own) {
      own = block_moments(ci, c % cols, c / cols, c % cols + 1, c / cols + 1);
      have_own = true;
    }
    // The window must fit the cell itself, not only on average: a large
    // window mostly on the ground fits a small box standing on it well
    // overall, and would hand the box's cells the ground's plane.
    if (cell_rms(own, f) <= kCellFactor * max_rms) best = &f;
  }
  return best;
}

// Plane per open cell (ws.open, a subset of the cells noise_level saw), scale
// by scale (largest first). A window with the cell at a corner is the centred
// window of the cell r cells away diagonally, so one centred fit per cell and
// scale serves all five candidates (those of the largest scale are
// noise_level's). Only the cells still without a plane are fitted at the
// next scale.
void choose_cell_planes(const CellIntegral& ci, int r_max, int r_min, double max_rms, int min_support,
                        CellChoice& ws) {
  ws.chosen.assign(static_cast<std::size_t>(ci.cols) * ci.rows, PlaneFit{});
  for (int r = r_max; !ws.open.empty(); r = std::max(r_min, r / 2)) {
    if (r != r_max) fit_candidates(ci, r, min_support, ws);
    ws.still_open.clear();
    for (const int c : ws.open) {
      const PlaneFit* best = best_candidate(ci, ws, c, r, max_rms);
      if (best)
        ws.chosen[static_cast<std::size_t>(c)] = *best;
      else if (r > r_min)
        ws.still_open.push_back(c);
    }
    ws.open.swap(ws.still_open);
    if (r == r_min) break;
  }
}

// Gravity prior (NormalConfig::gravity_snap_deg): a world normal within snap
// of up becomes up; one within snap of the horizontal plane loses its up
// component (a vertical face). Built scenes are mostly level ground and
// plumb walls; far from the camera stereo cannot tell them from planes a few
// degrees off (a 0.1 px disparity slope error tilts a wall 8 m away by ~10 deg).
cv::Vec3f snap_to_gravity(const cv::Vec3f& n, float cos_snap, float sin_snap) {
  if (!(n[2] == n[2])) return n;
  if (n[2] >= cos_snap) return {0, 0, 1};
  if (std::abs(n[2]) <= sin_snap) {
    const float h = std::sqrt(n[0] * n[0] + n[1] * n[1]);
    if (h > 0) return {n[0] / h, n[1] / h, 0};
  }
  return n;
}

cv::Vec3f world_normal(double a, double b, double g, double fx, double fy, const cv::Matx33f& R) {
  const cv::Vec3f n(static_cast<float>(-a * fx), static_cast<float>(-b * fy), static_cast<float>(-g));
  const float len = static_cast<float>(cv::norm(n));
  if (!(len > 0) || !std::isfinite(len)) return {NAN, NAN, NAN};
  return R * (n / len);
}

// Fallback for a pixel that no nearby cell plane predicts (a thin object, a
// small step): a direct fit over the pixels of the surrounding (2 radius + 1)^2
// window whose w is within max_step of its own.
cv::Vec3f local_fit(const cv::Mat& w, int x, int y, int radius, float max_step, int min_support, double cx,
                    double cy, double fx, double fy, const cv::Matx33f& R) {
  const float w0 = w.at<float>(y, x);
  double s[kMoments] = {};
  for (int yy = std::max(0, y - radius); yy <= std::min(w.rows - 1, y + radius); ++yy) {
    const float* r = w.ptr<float>(yy);
    const double v = yy - cy;
    for (int xx = std::max(0, x - radius); xx <= std::min(w.cols - 1, x + radius); ++xx) {
      const double d = r[xx];
      if (!(std::abs(r[xx] - w0) <= max_step)) continue;
      const double u = xx - cx;
      s[0] += 1, s[1] += u, s[2] += v, s[3] += u * u, s[4] += u * v, s[5] += v * v;
      s[6] += d, s[7] += u * d, s[8] += v * d;
    }
  }
  const double n = s[0];
  if (n < min_support) return {NAN, NAN, NAN};
  const double mu = s[1] / n, mv = s[2] / n, mw = s[6] / n;
  const double suu = s[3] - n * mu * mu, suv = s[4] - n * mu * mv, svv = s[5] - n * mv * mv;
  const double suw = s[7] - n * mu * mw, svw = s[8] - n * mv * mw;
  const double det = suu * svv - suv * suv;
  if (!(det > 1e-6 * std::max(1.0, suu * svv))) return {NAN, NAN, NAN};
  const double a = (svv * suw - suv * svw) / det, b = (suu * svw - suv * suw) / det;
  return world_normal(a, b, mw - a * mu - b * mv, fx, fy, R);
}

const float kUniformCos = static_cast<float>(std::cos(2.0 * CV_PI / 180.0));

struct Workspace {
  cv::Mat w;
  CellIntegral cells;
  CellChoice choice;
  std::vector<Plane> planes;
  std::vector<uchar> uniform;
  std::vector<int> col_cell, col_side;
  cv::Mat changed, fitted;  // per cell (CV_8U): depth differs from the reference's; normals fitted
};

// What every step of one estimate_normals call shares.
struct NormalJob {
  const CameraIntrinsics& camera;
  const NormalConfig& config;
  cv::Matx33f R;             // world from camera
  double k = 0;              // w = k / z
  int cell = 1;              // cell size, pixels
  int r_max = 1, r_min = 1;  // window half-sizes, cells
  bool snap = false;
  float cos_snap = 1, sin_snap = 0;
  Workspace& ws;

  cv::Vec3f snapped(const cv::Vec3f& n) const { return snap ? snap_to_gravity(n, cos_snap, sin_snap) : n; }
};

void check_inputs(const cv::Mat& depth, const CameraIntrinsics& camera, const NormalConfig& config) {
  if (depth.empty() || depth.type() != CV_32FC1)
    throw InputError("estimate_normals", 0, "depth must be a non-empty CV_32FC1 map");
  if (!(camera.fx > 0) || !(camera.fy > 0) || !std::isfinite(camera.cx) || !std::isfinite(camera.cy))
    throw InputError("estimate_normals", 0, "fx and fy must be positive, cx and cy finite");
  if (config.min_radius < 1 || config.max_radius < config.min_radius)
    throw InputError("estimate_normals", 0,
                     "need 1 <= min_radius <= max_radius, got " + std::to_string(config.min_radius) +
                         " and " + std::to_string(config.max_radius));
  if (config.cell_px < 1)
    throw InputError("estimate_normals", 0, "cell_px must be >= 1, got " + std::to_string(config.cell_px));
  if (!(config.reuse_tolerance_px >= 0))
    throw InputError("estimate_normals", 0,
                     "reuse_tolerance_px must be >= 0, got " + std::to_string(config.reuse_tolerance_px));
}

NormalJob make_job(const CameraIntrinsics& camera, const Pose& pose, const NormalConfig& config,
                   Workspace& ws) {
  NormalJob job{camera, config, cv::Matx33f(pose.R_world_from_camera), 0, 1,
                1,      1,      config.gravity_snap_deg > 0,           1, 0,
                ws};
  job.cos_snap = static_cast<float>(std::cos(config.gravity_snap_deg * CV_PI / 180.0));
  job.sin_snap = static_cast<float>(std::sin(config.gravity_snap_deg * CV_PI / 180.0));
  job.k = camera.fx * (camera.baseline_m > 0 ? camera.baseline_m : 0.1);
  // Cells no larger than a quarter of the largest window, so it spans >= 9 cells.
  job.cell = std::clamp(config.max_radius / 4, 1, config.cell_px);
  job.r_max = std::max(1, config.max_radius / job.cell);
  job.r_min = std::max(1, config.min_radius / job.cell);
  return job;
}

// Per cell, 1 where a pixel's w differs from the reference's by more than the
// tolerance or has a value where the reference has none (or the reverse).
// |k/z - k/z_ref| <= tol is tested as |z_ref - z| k <= tol z z_ref (no division).
void changed_cells(const NormalJob& job, const cv::Mat& depth, const cv::Mat& reference_depth) {
  const cv::Mat& w = job.ws.w;
  const CellIntegral& ci = job.ws.cells;
  job.ws.changed = cv::Mat::zeros(ci.rows, ci.cols, CV_8U);
  const float kf = static_cast<float>(job.k), tol = job.config.reuse_tolerance_px;
  cv::parallel_for_(cv::Range(0, ci.rows), [&](const cv::Range& range) {
    for (int gy = range.start; gy < range.end; ++gy) {
      uchar* out = job.ws.changed.ptr<uchar>(gy);
      for (int y = gy * job.cell; y < std::min(w.rows, (gy + 1) * job.cell); ++y) {
        const float* a = w.ptr<float>(y);
        const float* z = depth.ptr<float>(y);
        const float* zr = reference_depth.ptr<float>(y);
        for (int x = 0; x < w.cols; ++x) {
          const bool fa = a[x] == a[x];  // inverse_depth leaves NaN where there is no depth
          const bool fb = zr[x] > 0 && zr[x] < std::numeric_limits<float>::infinity();
          if (fa != fb || (fa && !(std::abs(zr[x] - z[x]) * kf <= tol * z[x] * zr[x]))) out[x / job.cell] = 1;
        }
      }
    }
  });
}

// Cells within `reach` cells (Chebyshev) of a marked one.
cv::Mat grown(const cv::Mat& cells, int reach) {
  cv::Mat out;
  cv::dilate(cells, out, cv::Mat::ones(2 * reach + 1, 2 * reach + 1, CV_8U), cv::Point(-1, -1), 1,
             cv::BORDER_CONSTANT, cv::Scalar(0));
  return out;
}

// The cells given a plane: those with pixels among `wanted` (all when empty).
void open_cells(const NormalJob& job, const cv::Mat& wanted) {
  const CellIntegral& ci = job.ws.cells;
  std::vector<int>& open = job.ws.choice.open;
  open.clear();
  for (int gy = 0; gy < ci.rows; ++gy)
    for (int gx = 0; gx < ci.cols; ++gx)
      if ((wanted.empty() || wanted.at<uchar>(gy, gx)) && ci.has_pixels(gy * ci.cols + gx))
        open.push_back(gy * ci.cols + gx);
}

// The chosen fit of every cell as a plane in w and its (snapped) world normal.
void cell_planes(NormalJob& job) {
  const std::vector<PlaneFit>& fits = job.ws.choice.chosen;
  std::vector<Plane>& planes = job.ws.planes;
  planes.resize(fits.size());  // every element written below: one pass, no clearing first
  for (std::size_t i = 0; i < fits.size(); ++i) {
    planes[i] = Plane{};
    if (fits[i].ok) {
      planes[i].a = static_cast<float>(fits[i].a);
      planes[i].b = static_cast<float>(fits[i].b);
      planes[i].g = static_cast<float>(fits[i].g);
      planes[i].normal_world =
          job.snapped(world_normal(fits[i].a, fits[i].b, fits[i].g, job.camera.fx, job.camera.fy, job.R));
    }
  }
}

// Whether the cell's eight neighbours carry nearly its plane: normals within
// kUniformCos and w within tol_w at the cell's four corners.
bool same_plane_around(const NormalJob& job, int gx, int gy, float tol_w) {
  const CellIntegral& ci = job.ws.cells;
  const Plane& p = job.ws.planes[static_cast<std::size_t>(gy) * ci.cols + gx];
  if (!p.ok()) return false;
  const float u0 = static_cast<float>(gx * job.cell - job.camera.cx),
              v0 = static_cast<float>(gy * job.cell - job.camera.cy);
  const float u1 = u0 + static_cast<float>(job.cell - 1), v1 = v0 + static_cast<float>(job.cell - 1);
  for (int ny = std::max(0, gy - 1); ny <= std::min(ci.rows - 1, gy + 1); ++ny)
    for (int nx = std::max(0, gx - 1); nx <= std::min(ci.cols - 1, gx + 1); ++nx) {
      const Plane& q = job.ws.planes[static_cast<std::size_t>(ny) * ci.cols + nx];
      const float da = q.a - p.a, db = q.b - p.b, dg = q.g - p.g;
      const bool same =
          q.ok() && q.normal_world.dot(p.normal_world) > kUniformCos &&
          std::abs(da * u0 + db * v0 + dg) <= tol_w && std::abs(da * u1 + db * v0 + dg) <= tol_w &&
          std::abs(da * u0 + db * v1 + dg) <= tol_w && std::abs(da * u1 + db * v1 + dg) <= tol_w;
      if (!same) return false;
    }
  return true;
}

// A cell is uniform when its eight neighbours carry nearly the same plane
// (normals within 2 deg, which stereo noise gives between neighbouring
// windows, and w within a quarter of max_step_px over the cell): its pixels
// need no choice. Creases and steps are not uniform. Only the fitted cells
// are looked at.
void mark_uniform_cells(NormalJob& job) {
  const CellIntegral& ci = job.ws.cells;
  job.ws.uniform.assign(job.ws.planes.size(), 0);
  const float tol_w = 0.25f * job.config.max_step_px;
  cv::parallel_for_(cv::Range(0, ci.rows), [&](const cv::Range& range) {
    for (int gy = range.start; gy < range.end; ++gy) {
      const uchar* fitted = job.ws.fitted.ptr<uchar>(gy);
      for (int gx = 0; gx < ci.cols; ++gx)
        if (fitted[gx])
          job.ws.uniform[static_cast<std::size_t>(gy) * ci.cols + gx] = same_plane_around(job, gx, gy, tol_w);
    }
  });
}

// Per column: its cell, and the neighbouring cell on its side of the cell centre.
void column_cells(NormalJob& job, int cols) {
  const int grid_cols = job.ws.cells.cols;
  job.ws.col_cell.resize(static_cast<std::size_t>(cols));
  job.ws.col_side.resize(static_cast<std::size_t>(cols));
  for (int x = 0; x < cols; ++x) {
    const int gx = x / job.cell;
    job.ws.col_cell[static_cast<std::size_t>(x)] = gx;
    job.ws.col_side[static_cast<std::size_t>(x)] =
        std::clamp(2 * (x - gx * job.cell) + 1 < job.cell ? gx - 1 : gx + 1, 0, grid_cols - 1);
  }
}

// One pixel row's view of the cell planes: the row's own cell row and the
// one on its side (its two nearest), and the pixel row's v.
struct RowPlanes {
  const Plane* own;
  const Plane* side;
  const uchar* uniform;
  float v;
};

RowPlanes row_planes(const NormalJob& job, int y) {
  const CellIntegral& ci = job.ws.cells;
  const int gy = y / job.cell;
  const int gy2 = std::clamp(2 * (y - gy * job.cell) + 1 < job.cell ? gy - 1 : gy + 1, 0, ci.rows - 1);
  return {&job.ws.planes[static_cast<std::size_t>(gy) * ci.cols],
          &job.ws.planes[static_cast<std::size_t>(gy2) * ci.cols],
          &job.ws.uniform[static_cast<std::size_t>(gy) * ci.cols],
          static_cast<float>(y) - static_cast<float>(job.camera.cy)};
}

// A pixel that no nearby plane predicts within max_step_px: a local fit.
cv::Vec3f unpredicted_normal(const NormalJob& job, int x, int y) {
  return job.snapped(local_fit(job.ws.w, x, y, std::max(2, job.config.min_radius), job.config.max_step_px,
                               job.config.min_support, job.camera.cx, job.camera.cy, job.camera.fx,
                               job.camera.fy, job.R));
}

// The normal of pixel (x, y) with w = wx: a uniform cell's plane, else the
// plane among the 2x2 nearest cells' that predicts wx best, else a local fit.
cv::Vec3f pixel_normal(const NormalJob& job, const RowPlanes& rp, int x, int y, float wx) {
  if (!std::isfinite(wx)) return {NAN, NAN, NAN};
  const int gx = job.ws.col_cell[static_cast<std::size_t>(x)];
  if (rp.uniform[gx]) return rp.own[gx].normal_world;
  const int gx2 = job.ws.col_side[static_cast<std::size_t>(x)];
  const float u = static_cast<float>(x) - static_cast<float>(job.camera.cx);
  const Plane* best = nullptr;
  float best_err = job.config.max_step_px;
  for (const Plane* p : {rp.own + gx, rp.own + gx2, rp.side + gx, rp.side + gx2}) {
    const float err = std::abs(p->a * u + p->b * rp.v + p->g - wx);  // NaN for a cell without a plane
    if (err <= best_err) {
      best_err = err;
      best = p;
    }
  }
  return best ? best->normal_world : unpredicted_normal(job, x, y);
}

// pixel_normal for the four pixels [x, x + 4) of one 4-pixel-wide cell, the
// four candidate planes' predictions in four lanes at once. The same float
// operations in the same order as pixel_normal's (the lanes are IEEE
// single-precision like the scalar code's), and the same choice: a later
// candidate wins a tie, a NaN prediction never wins; so the same bits.
void cell_normals_x4(const NormalJob& job, const RowPlanes& rp, int x, int y, const float* wr,
                     cv::Vec3f* out) {
  const int gx = job.ws.col_cell[static_cast<std::size_t>(x)];
  if (rp.uniform[gx]) {
    for (int i = 0; i < 4; ++i)
      out[x + i] = std::isfinite(wr[x + i]) ? rp.own[gx].normal_world : cv::Vec3f(NAN, NAN, NAN);
    return;
  }
  // Columns x, x+1 take the neighbour cell on the left, x+2, x+3 the one on the right.
  const int left = job.ws.col_side[static_cast<std::size_t>(x)],
            right = job.ws.col_side[static_cast<std::size_t>(x) + 2];
  const Plane* candidates[4][4] = {{rp.own + gx, rp.own + left, rp.side + gx, rp.side + left},
                                   {rp.own + gx, rp.own + left, rp.side + gx, rp.side + left},
                                   {rp.own + gx, rp.own + right, rp.side + gx, rp.side + right},
                                   {rp.own + gx, rp.own + right, rp.side + gx, rp.side + right}};
  const float cxf = static_cast<float>(job.camera.cx);
  const cv::v_float32x4 w4 = cv::v_load(wr + x), v4 = cv::v_setall_f32(rp.v);
  const cv::v_float32x4 u4(static_cast<float>(x) - cxf, static_cast<float>(x + 1) - cxf,
                           static_cast<float>(x + 2) - cxf, static_cast<float>(x + 3) - cxf);
  cv::v_float32x4 best_err = cv::v_setall_f32(job.config.max_step_px), best = cv::v_setall_f32(-1.0f);
  for (int k = 0; k < 4; ++k) {
    const Plane *p0 = candidates[0][k], *p2 = candidates[2][k];
    const cv::v_float32x4 a(p0->a, p0->a, p2->a, p2->a), b(p0->b, p0->b, p2->b, p2->b),
        g(p0->g, p0->g, p2->g, p2->g);
    const cv::v_float32x4 err = cv::v_abs(a * u4 + b * v4 + g - w4);
    const cv::v_float32x4 better = err <= best_err;
    best_err = cv::v_select(better, err, best_err);
    best = cv::v_select(better, cv::v_setall_f32(static_cast<float>(k)), best);
  }
  float chosen[4];
  cv::v_store(chosen, best);
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(wr[x + i]))
      out[x + i] = cv::Vec3f(NAN, NAN, NAN);
    else if (chosen[i] >= 0)
      out[x + i] = candidates[i][static_cast<int>(chosen[i])]->normal_world;
    else
      out[x + i] = unpredicted_normal(job, x + i, y);
  }
}

// Normals of row y over columns [x0, x1) (x0 at a cell's first column):
// four pixels at a time where the cells are 4 pixels wide.
void row_normals(const NormalJob& job, int y, int x0, int x1, cv::Vec3f* out) {
  const RowPlanes rp = row_planes(job, y);
  const float* wr = job.ws.w.ptr<float>(y);
  int x = x0;
  if (job.cell == 4)
    for (; x + 4 <= x1; x += 4) cell_normals_x4(job, rp, x, y, wr, out);
  for (; x < x1; ++x) out[x] = pixel_normal(job, rp, x, y, wr[x]);
}

// The fitted cells' pixels of `normals` (the others are left as they are);
// returns how many pixels that is.
std::size_t fitted_normals(const NormalJob& job, cv::Mat& normals) {
  const cv::Mat& fitted = job.ws.fitted;
  cv::parallel_for_(cv::Range(0, normals.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const uchar* f = fitted.ptr<uchar>(y / job.cell);
      cv::Vec3f* out = normals.ptr<cv::Vec3f>(y);
      for (int gx = 0; gx < fitted.cols;) {
        if (!f[gx]) {
          ++gx;
          continue;
        }
        const int span_start = gx;
        while (gx < fitted.cols && f[gx]) ++gx;
        row_normals(job, y, span_start * job.cell, std::min(normals.cols, gx * job.cell), out);
      }
    }
  });
  std::size_t pixels = 0;
  for (int gy = 0; gy < fitted.rows; ++gy)
    for (int gx = 0; gx < fitted.cols; ++gx)
      if (fitted.at<uchar>(gy, gx))
        pixels += static_cast<std::size_t>(std::min(normals.cols, (gx + 1) * job.cell) - gx * job.cell) *
                  static_cast<std::size_t>(std::min(normals.rows, (gy + 1) * job.cell) - gy * job.cell);
  return pixels;
}

// Which cells get fitted normals (ws.fitted) and which cells get planes
// (ws.choice.open). Without a reference: all. With one: the changed cells and
// their neighbours (a pixel takes a plane of its 2x2 nearest cells, so a
// pixel next to a changed cell may take that cell's new plane), and planes
// for the cells next to those (the uniform test and the 2x2 choice read them).
void select_cells(NormalJob& job, const cv::Mat& depth, const NormalReference* reference,
                  NormalEstimate& out) {
  const CellIntegral& ci = job.ws.cells;
  if (!reference) {
    job.ws.fitted = cv::Mat(ci.rows, ci.cols, CV_8U, cv::Scalar(1));
    open_cells(job, cv::Mat());
    out.changed_cells = static_cast<std::size_t>(ci.rows) * ci.cols;
    return;
  }
  changed_cells(job, depth, reference->depth);
  out.changed_cells = static_cast<std::size_t>(cv::countNonZero(job.ws.changed));
  job.ws.fitted = grown(job.ws.changed, 1);
  open_cells(job, grown(job.ws.fitted, 1));
}

NormalEstimate estimate(const cv::Mat& depth, const CameraIntrinsics& camera, const Pose& pose,
                        const NormalConfig& config, const NormalReference* reference, cv::Mat out_buffer) {
  check_inputs(depth, camera, config);
  // Scratch buffers reused between calls on one thread (the maps are large and
  // per-frame); frames prepared on other threads have their own.
  thread_local Workspace ws;
  NormalJob job = make_job(camera, pose, config, ws);
  NormalEstimate out;
  inverse_depth(depth, job.k, ws.w);
  cell_integral(ws.w, job.cell, camera.cx, camera.cy, ws.cells);
  // The noise level is the whole map's, so a fitted cell gets the plane a
  // fit of the whole map would give it.
  out.noise_px = noise_level(ws.cells, job.r_max, config.max_residual_px, config.min_support, ws.choice);
  select_cells(job, depth, reference, out);
  if (reference && out.changed_cells == 0) {
    out.normals_world = reference->normals_world.clone();
    return out;
  }
  choose_cell_planes(ws.cells, job.r_max, job.r_min, out.noise_px, config.min_support, ws.choice);
  cell_planes(job);
  mark_uniform_cells(job);
  column_cells(job, depth.cols);
  // Every pixel is written: by a fit, or from the reference.
  if (reference)
    out.normals_world = reference->normals_world.clone();
  else if (out_buffer.size() == depth.size() && out_buffer.type() == CV_32FC3)
    out.normals_world = out_buffer;
  else
    out.normals_world = cv::Mat(depth.size(), CV_32FC3);
  out.fitted_px = fitted_normals(job, out.normals_world);
  return out;
}

}  // namespace

cv::Mat estimate_normals(const cv::Mat& depth, const CameraIntrinsics& camera, const Pose& pose,
                         const NormalConfig& config, cv::Mat out) {
  return estimate(depth, camera, pose, config, nullptr, std::move(out)).normals_world;
}

NormalEstimate estimate_normals(const cv::Mat& depth, const CameraIntrinsics& camera, const Pose& pose,
                                const NormalConfig& config, const NormalReference& reference) {
  return estimate(depth, camera, pose, config, reference.usable_for(depth) ? &reference : nullptr, cv::Mat());
}

}  // namespace probeless
