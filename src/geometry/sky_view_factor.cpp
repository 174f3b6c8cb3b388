// Dense V_sky: marched on a coarse grid of the full-resolution depth map and
// upsampled edge-aware (joint bilateral on depth and normal), with a direct
// march wherever no grid neighbour lies on the same surface.
#include "hemisphere_marcher.hpp"

#include "probeless/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace probeless {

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

}  // namespace

cv::Mat sky_view_factor(const cv::Mat& depth, const cv::Mat& normals_world, const CameraIntrinsics& camera,
                        const Pose& pose, const VskyConfig& config) {
  hemisphere::check_inputs("sky_view_factor", depth, normals_world, camera, config);
  const hemisphere::Marcher m(depth, camera, pose, config);
  const cv::Mat no_rgb;
  const cv::Vec3f no_fill(NAN, NAN, NAN);
  auto direct = [&](int x, int y) {
    return m.sample(x, y, normals_world.ptr<cv::Vec3f>(y)[x], no_rgb, no_fill).vsky;
  };
  cv::Mat vsky(depth.size(), CV_32F, cv::Scalar(NAN));
  const int s = config.dense_stride;
  if (s == 1) {
    cv::parallel_for_(cv::Range(0, depth.rows), [&](const cv::Range& rows) {
      for (int y = rows.start; y < rows.end; ++y)
        for (int x = 0; x < depth.cols; ++x) vsky.ptr<float>(y)[x] = direct(x, y);
    });
    return vsky;
  }
  // Grid nodes at (gx s, gy s), the last row/column clamped onto the border.
  const int gw = (depth.cols - 1 + s - 1) / s + 1, gh = (depth.rows - 1 + s - 1) / s + 1;
  auto node_x = [&](int gx) { return std::min(gx * s, depth.cols - 1); };
  auto node_y = [&](int gy) { return std::min(gy * s, depth.rows - 1); };
  cv::Mat grid(gh, gw, CV_32F);
  cv::parallel_for_(cv::Range(0, gh), [&](const cv::Range& rows) {
    for (int gy = rows.start; gy < rows.end; ++gy)
      for (int gx = 0; gx < gw; ++gx) grid.ptr<float>(gy)[gx] = direct(node_x(gx), node_y(gy));
  });
  cv::parallel_for_(cv::Range(0, depth.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const int gy0 = std::min(y / s, gh - 1), gy1 = std::min(gy0 + 1, gh - 1);
      const int y0 = node_y(gy0), y1 = node_y(gy1);
      const float fy = y1 > y0 ? static_cast<float>(y - y0) / static_cast<float>(y1 - y0) : 0.0f;
      const float* zrow = depth.ptr<float>(y);
      const cv::Vec3f* nrow = normals_world.ptr<cv::Vec3f>(y);
      float* out = vsky.ptr<float>(y);
      for (int x = 0; x < depth.cols; ++x) {
        const float z = zrow[x];
        const cv::Vec3f n = nrow[x];
        if (!(std::isfinite(z) && z > 0) || !finite3(n)) continue;
        const int gx0 = std::min(x / s, gw - 1), gx1 = std::min(gx0 + 1, gw - 1);
        const int x0 = node_x(gx0), x1 = node_x(gx1);
        const float fx = x1 > x0 ? static_cast<float>(x - x0) / static_cast<float>(x1 - x0) : 0.0f;
        float sum = 0, wsum = 0;
        const int gxs[2] = {gx0, gx1}, gys[2] = {gy0, gy1};
        const float wx[2] = {1 - fx, fx}, wy[2] = {1 - fy, fy};
        for (int j = 0; j < 2; ++j)
          for (int i = 0; i < 2; ++i) {
            const float wb = wx[i] * wy[j];
            if (wb <= 0 && !(i == 0 && j == 0)) continue;
            const float v = grid.ptr<float>(gys[j])[gxs[i]];
            if (!std::isfinite(v)) continue;
            const int px = node_x(gxs[i]), py = node_y(gys[j]);
            const float w = (wb + 1e-4f) *
                            similarity(z, n, depth.ptr<float>(py)[px], normals_world.ptr<cv::Vec3f>(py)[px]);
            sum += w * v;
            wsum += w;
          }
        out[x] = wsum > 0 ? sum / wsum : direct(x, y);
      }
    }
  });
  return vsky;
}

}  // namespace probeless
