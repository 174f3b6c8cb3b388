// Normals from local plane fits in inverse depth (see geometry.hpp).
//
// A plane n.X = c seen by a pinhole camera has inverse depth affine in the
// pixel: 1/z = (n_x (u-cx)/fx + n_y (v-cy)/fy + n_z) / c. With w = k/z (k =
// fx*baseline, i.e. w is disparity in pixels, where stereo noise is roughly
// uniform) a least-squares fit w = a (u-cx) + b (v-cy) + g over a window gives
// the camera normal n ~ -(a fx, b fy, g), the sign making it face the camera.
// The window sums (1, u, v, uu, uv, vv, w, uw, vw, ww over valid pixels) come
// from integral images, so any window costs O(1).
#include "probeless/error.hpp"
#include "probeless/geometry.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>

namespace probeless {

namespace {

constexpr int kMoments = 10;  // 1, u, v, uu, uv, vv, w, uw, vw, ww
using Moments = std::array<double, kMoments>;

// Disparity-like inverse depth: w = k / z, NaN where there is no depth.
cv::Mat inverse_depth(const cv::Mat& depth, double k) {
  cv::Mat w(depth.size(), CV_32F);
  for (int y = 0; y < depth.rows; ++y) {
    const float* z = depth.ptr<float>(y);
    float* o = w.ptr<float>(y);
    for (int x = 0; x < depth.cols; ++x) {
      const float v = std::isfinite(z[x]) && z[x] > 0 ? static_cast<float>(k / z[x]) : NAN;
      o[x] = std::isfinite(v) && v > 0 ? v : NAN;
    }
  }
  return w;
}

// Chessboard distance of every pixel to the nearest depth discontinuity (a
// jump between valid 4-neighbours, or the border of a hole); a window of
// half-size < distance crosses none. Edge fragments of fewer than
// min_edge_pixels (8-connected) are stereo outliers and speckle holes, not
// object outlines, and are dropped: they would shrink every window near them.
cv::Mat distance_to_edges(const cv::Mat& w, float max_step, int min_edge_pixels) {
  cv::Mat edge(w.size(), CV_8U, cv::Scalar(0));
  auto jump = [&](float a, float b) { return !std::isfinite(b) || std::abs(a - b) > max_step; };
  for (int y = 0; y < w.rows; ++y) {
    const float* r = w.ptr<float>(y);
    const float* up = y > 0 ? w.ptr<float>(y - 1) : nullptr;
    const float* dn = y + 1 < w.rows ? w.ptr<float>(y + 1) : nullptr;
    uchar* e = edge.ptr<uchar>(y);
    for (int x = 0; x < w.cols; ++x) {
      const float v = r[x];
      if (!std::isfinite(v)) continue;
      if ((x > 0 && jump(v, r[x - 1])) || (x + 1 < w.cols && jump(v, r[x + 1])) || (up && jump(v, up[x])) ||
          (dn && jump(v, dn[x])))
        e[x] = 255;
    }
  }
  if (min_edge_pixels > 1) {
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(edge, labels, stats, centroids, 8, CV_32S);
    std::vector<uchar> keep(static_cast<std::size_t>(n), 0);
    for (int i = 1; i < n; ++i)
      keep[static_cast<std::size_t>(i)] = stats.at<int>(i, cv::CC_STAT_AREA) >= min_edge_pixels;
    for (int y = 0; y < w.rows; ++y) {
      const int* l = labels.ptr<int>(y);
      uchar* e = edge.ptr<uchar>(y);
      for (int x = 0; x < w.cols; ++x)
        if (e[x] && !keep[static_cast<std::size_t>(l[x])]) e[x] = 0;
    }
  }
  cv::Mat clear = edge == 0;
  cv::Mat dist;
  cv::distanceTransform(clear, dist, cv::DIST_C, 3, CV_32F);
  return dist;
}

// Integral images of the moments, (rows+1) x (cols+1) x kMoments doubles.
std::vector<double> moment_integrals(const cv::Mat& w, double cx, double cy) {
  const int W = w.cols + 1;
  std::vector<double> I(static_cast<std::size_t>(W) * (w.rows + 1) * kMoments, 0.0);
  Moments row{};
  for (int y = 0; y < w.rows; ++y) {
    row.fill(0.0);
    const float* r = w.ptr<float>(y);
    const double v = y - cy;
    double* above = &I[(static_cast<std::size_t>(y) * W + 1) * kMoments];
    double* out = &I[(static_cast<std::size_t>(y + 1) * W + 1) * kMoments];
    for (int x = 0; x < w.cols; ++x) {
      const double d = r[x];
      if (std::isfinite(d)) {
        const double u = x - cx;
        row[0] += 1;
        row[1] += u;
        row[2] += v;
        row[3] += u * u;
        row[4] += u * v;
        row[5] += v * v;
        row[6] += d;
        row[7] += u * d;
        row[8] += v * d;
        row[9] += d * d;
      }
      for (int k = 0; k < kMoments; ++k) out[x * kMoments + k] = above[x * kMoments + k] + row[k];
    }
  }
  return I;
}

struct PlaneFit {
  bool ok = false;
  double a = 0, b = 0, g = 0, rms = 0;
};

PlaneFit fit_window(const std::vector<double>& I, int W, int x0, int y0, int x1, int y1, int min_support) {
  // Sums over [x0, x1) x [y0, y1).
  const double* p11 = &I[(static_cast<std::size_t>(y1) * W + x1) * kMoments];
  const double* p01 = &I[(static_cast<std::size_t>(y0) * W + x1) * kMoments];
  const double* p10 = &I[(static_cast<std::size_t>(y1) * W + x0) * kMoments];
  const double* p00 = &I[(static_cast<std::size_t>(y0) * W + x0) * kMoments];
  Moments s;
  for (int k = 0; k < kMoments; ++k) s[k] = p11[k] - p01[k] - p10[k] + p00[k];
  PlaneFit f;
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
  f.ok = std::isfinite(f.a) && std::isfinite(f.b) && std::isfinite(f.g);
  return f;
}

}  // namespace

cv::Mat estimate_normals(const cv::Mat& depth, const CameraIntrinsics& camera, const Pose& pose,
                         const NormalConfig& config) {
  if (depth.empty() || depth.type() != CV_32FC1)
    throw InputError("estimate_normals", 0, "depth must be a non-empty CV_32FC1 map");
  if (!(camera.fx > 0) || !(camera.fy > 0))
    throw InputError("estimate_normals", 0, "fx and fy must be positive");
  if (config.min_radius < 1 || config.max_radius < config.min_radius)
    throw InputError("estimate_normals", 0, "need 1 <= min_radius <= max_radius");

  const double k = camera.fx * (camera.baseline_m > 0 ? camera.baseline_m : 0.1);
  const cv::Mat w = inverse_depth(depth, k);
  const cv::Mat dist = distance_to_edges(w, config.max_step_px, config.min_edge_pixels);
  const std::vector<double> I = moment_integrals(w, camera.cx, camera.cy);
  const int W = depth.cols + 1;
  const cv::Matx33f R(pose.R_world_from_camera);
  const double fx = camera.fx, fy = camera.fy;

  cv::Mat normals(depth.size(), CV_32FC3, cv::Scalar::all(NAN));
  cv::parallel_for_(cv::Range(0, depth.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const float* wr = w.ptr<float>(y);
      const float* dr = dist.ptr<float>(y);
      cv::Vec3f* out = normals.ptr<cv::Vec3f>(y);
      for (int x = 0; x < depth.cols; ++x) {
        if (!std::isfinite(wr[x])) continue;
        int r = std::clamp(static_cast<int>(dr[x]) - 1, config.min_radius, config.max_radius);
        for (;;) {
          const PlaneFit f =
              fit_window(I, W, std::max(0, x - r), std::max(0, y - r), std::min(depth.cols, x + r + 1),
                         std::min(depth.rows, y + r + 1), config.min_support);
          if (f.ok && f.rms <= config.max_residual_px) {
            cv::Vec3f n(static_cast<float>(-f.a * fx), static_cast<float>(-f.b * fy),
                        static_cast<float>(-f.g));
            const float len = static_cast<float>(cv::norm(n));
            if (len > 0 && std::isfinite(len)) out[x] = R * (n / len);
            break;
          }
          if (r <= config.min_radius) break;
          r = std::max(config.min_radius, r / 2);
        }
      }
    }
  });
  return normals;
}

}  // namespace probeless
