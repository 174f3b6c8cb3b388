// Hemisphere integrals (V_sky, sky moment M, indirect irradiance G) by ray
// marching through the depth buffer; estimators in geometry.hpp.
#include "probeless/error.hpp"
#include "probeless/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace probeless {

namespace {

// Cosine-weighted directions in the local frame (z = normal): a Fibonacci
// spiral of N points, uniform on the unit disk, lifted to the hemisphere
// (Malley's method), so each carries the same share of the cosine integral.
std::vector<cv::Vec3f> cosine_directions(int n) {
  std::vector<cv::Vec3f> dirs;
  dirs.reserve(static_cast<std::size_t>(n));
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double r = std::sqrt((i + 0.5) / n);
    const double phi = i * golden;
    dirs.emplace_back(static_cast<float>(r * std::cos(phi)), static_cast<float>(r * std::sin(phi)),
                      static_cast<float>(std::sqrt(std::max(0.0, 1.0 - r * r))));
  }
  return dirs;
}

// Orthonormal tangents of a unit normal (Duff et al. 2017, branchless).
void tangent_frame(const cv::Vec3f& n, cv::Vec3f& t1, cv::Vec3f& t2) {
  const float s = std::copysign(1.0f, n[2]);
  const float a = -1.0f / (s + n[2]);
  const float b = n[0] * n[1] * a;
  t1 = cv::Vec3f(1.0f + s * n[0] * n[0] * a, s * b, -s * n[0]);
  t2 = cv::Vec3f(b, s + n[1] * n[1] * a, -n[1]);
}

enum class RayEnd { Open, Hit };

struct Marcher {
  const cv::Mat& depth;
  const CameraIntrinsics& cam;
  cv::Matx33f R_cw;  // camera from world
  cv::Matx33f R_wc;
  std::vector<float> t;  // step distances
  std::vector<cv::Vec3f> local_dirs;
  VskyConfig cfg;

  Marcher(const cv::Mat& d, const CameraIntrinsics& c, const Pose& pose, const VskyConfig& config)
      : depth(d),
        cam(c),
        R_cw(cv::Matx33f(pose.R_world_from_camera).t()),
        R_wc(pose.R_world_from_camera),
        cfg(config) {
    const int steps = std::max(1, cfg.steps);
    const float t0 = std::max(1e-3f, cfg.min_distance_m), t1 = std::max(t0, cfg.max_distance_m);
    for (int k = 0; k < steps; ++k)
      t.push_back(steps == 1 ? t0
                             : t0 * std::pow(t1 / t0, static_cast<float>(k) / static_cast<float>(steps - 1)));
    local_dirs = cosine_directions(std::max(1, cfg.directions));
  }

  // Marches from camera point o along camera direction d; on a hit, (hx, hy) is the pixel.
  RayEnd march(const cv::Vec3f& o, const cv::Vec3f& d, int& hx, int& hy) const {
    const float fx = static_cast<float>(cam.fx), fy = static_cast<float>(cam.fy);
    const float cx = static_cast<float>(cam.cx), cy = static_cast<float>(cam.cy);
    const int W = depth.cols, H = depth.rows;
    float prev_z = o[2];
    for (const float tk : t) {
      const cv::Vec3f p = o + tk * d;
      if (p[2] <= 1e-3f) return RayEnd::Open;  // behind the camera: out of view
      const float iz = 1.0f / p[2];
      const int u = static_cast<int>(std::lround(fx * p[0] * iz + cx));
      const int v = static_cast<int>(std::lround(fy * p[1] * iz + cy));
      if (u < 0 || v < 0 || u >= W || v >= H) return RayEnd::Open;
      const float D = depth.ptr<float>(v)[u];
      if (std::isfinite(D)) {
        const float behind = p[2] - D;
        const float thick = cfg.thickness_m + cfg.relative_thickness * D + std::abs(p[2] - prev_z);
        if (behind > 0 && behind <= thick) {
          hx = u;
          hy = v;
          return RayEnd::Hit;
        }
      }
      prev_z = p[2];
    }
    return RayEnd::Open;
  }

  // One pixel: all directions. rgb may be empty (no colour gathering).
  HemisphereSample sample(int x, int y, const cv::Mat& normals, const cv::Mat& rgb,
                          const cv::Vec3f& fill) const {
    HemisphereSample out;
    const float z = depth.ptr<float>(y)[x];
    const cv::Vec3f nw = normals.ptr<cv::Vec3f>(y)[x];
    if (!(std::isfinite(z) && z > 0) || !std::isfinite(nw[0]) || !std::isfinite(nw[1]) ||
        !std::isfinite(nw[2]))
      return out;
    const float len = static_cast<float>(cv::norm(nw));
    if (!(len > 0.5f)) return out;
    const cv::Vec3f n = nw / len;
    const cv::Vec3f xc((static_cast<float>(x) - static_cast<float>(cam.cx)) * z / static_cast<float>(cam.fx),
                       (static_cast<float>(y) - static_cast<float>(cam.cy)) * z / static_cast<float>(cam.fy),
                       z);
    const cv::Vec3f nc = R_cw * n;
    const cv::Vec3f o = xc + cfg.start_offset_m * nc;
    cv::Vec3f t1, t2;
    tangent_frame(n, t1, t2);

    int n_sky = 0, n_sky_vis = 0, n_sky_hit = 0, n_gnd = 0, n_gnd_hit = 0;
    double dz_sky = 0, dz_vis = 0;
    cv::Vec3d g_sky(0, 0, 0), g_gnd(0, 0, 0);
    bool fill_needed = false;
    for (const cv::Vec3f& l : local_dirs) {
      const cv::Vec3f dw = l[0] * t1 + l[1] * t2 + l[2] * n;
      const cv::Vec3f dc = R_cw * dw;
      int hx = 0, hy = 0;
      const RayEnd end = march(o, dc, hx, hy);
      cv::Vec3f colour = fill;
      if (end == RayEnd::Hit && !rgb.empty()) {
        const cv::Vec3f c = rgb.ptr<cv::Vec3f>(hy)[hx];
        if (std::isfinite(c[0]) && std::isfinite(c[1]) && std::isfinite(c[2])) colour = c;
      }
      if (dw[2] > 0) {
        ++n_sky;
        dz_sky += dw[2];
        if (end == RayEnd::Open) {
          ++n_sky_vis;
          dz_vis += dw[2];
        } else {
          ++n_sky_hit;
          g_sky += cv::Vec3d(colour);
        }
      } else {
        ++n_gnd;
        if (end == RayEnd::Hit) ++n_gnd_hit;
        if (end == RayEnd::Open) fill_needed = true;
        g_gnd += cv::Vec3d(colour);
      }
    }
    const double nz = std::clamp(static_cast<double>(n[2]), -1.0, 1.0);
    const double v_open = (1.0 + nz) / 2.0;
    const double th = std::acos(nz);
    const double m_open =
        std::max(0.0, 2.0 / (3.0 * std::numbers::pi) * ((std::numbers::pi - th) * nz + std::sin(th)));
    const double sky_share = n_sky > 0 ? static_cast<double>(n_sky_vis) / n_sky : 1.0;
    out.vsky = static_cast<float>(v_open * sky_share);
    out.sky_moment = static_cast<float>(dz_sky > 0 ? m_open * dz_vis / dz_sky : m_open);
    out.hit_fraction = static_cast<float>((n_sky > 0 ? v_open * n_sky_hit / n_sky : 0.0) +
                                          (n_gnd > 0 ? (1.0 - v_open) * n_gnd_hit / n_gnd : 0.0));
    if (!rgb.empty()) {
      cv::Vec3d g(0, 0, 0);
      if (n_sky > 0) g += g_sky * (v_open / n_sky);
      if (n_gnd > 0) g += g_gnd * ((1.0 - v_open) / n_gnd);
      g *= std::numbers::pi;
      const bool fill_ok = std::isfinite(fill[0]) && std::isfinite(fill[1]) && std::isfinite(fill[2]);
      if (fill_needed && !fill_ok) g = cv::Vec3d(NAN, NAN, NAN);
      out.indirect = cv::Vec3f(g);
    }
    return out;
  }
};

void check_inputs(const char* where, const cv::Mat& depth, const cv::Mat& normals,
                  const CameraIntrinsics& cam, const VskyConfig& cfg) {
  if (depth.empty() || depth.type() != CV_32FC1)
    throw InputError(where, 0, "depth must be a non-empty CV_32FC1 map");
  if (normals.type() != CV_32FC3 || normals.size() != depth.size())
    throw InputError(where, 0, "normals_world must be CV_32FC3 of the depth map's size");
  if (!(cam.fx > 0) || !(cam.fy > 0)) throw InputError(where, 0, "fx and fy must be positive");
  if (cfg.directions < 1 || cfg.steps < 1)
    throw InputError(where, 0,
                     "directions and steps must be positive (got " + std::to_string(cfg.directions) + ", " +
                         std::to_string(cfg.steps) + ")");
  if (!std::isfinite(cfg.max_distance_m) || !std::isfinite(cfg.min_distance_m) ||
      !std::isfinite(cfg.thickness_m))
    throw InputError(where, 0, "VskyConfig distances must be finite");
}

}  // namespace

cv::Mat sky_view_factor(const cv::Mat& depth, const cv::Mat& normals_world, const CameraIntrinsics& camera,
                        const Pose& pose, const VskyConfig& config) {
  check_inputs("sky_view_factor", depth, normals_world, camera, config);
  const Marcher m(depth, camera, pose, config);
  cv::Mat vsky(depth.size(), CV_32F, cv::Scalar(NAN));
  const cv::Mat no_rgb;
  const cv::Vec3f no_fill(NAN, NAN, NAN);
  cv::parallel_for_(cv::Range(0, depth.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      float* out = vsky.ptr<float>(y);
      for (int x = 0; x < depth.cols; ++x) out[x] = m.sample(x, y, normals_world, no_rgb, no_fill).vsky;
    }
  });
  return vsky;
}

cv::Vec3f mean_upward_rgb(const cv::Mat& normals_world, const cv::Mat& linear_rgb, float min_normal_z) {
  if (normals_world.type() != CV_32FC3 || linear_rgb.type() != CV_32FC3 ||
      normals_world.size() != linear_rgb.size())
    throw InputError("mean_upward_rgb", 0, "normals_world and linear_rgb must be CV_32FC3 of one size");
  cv::Vec3d sum(0, 0, 0);
  std::size_t count = 0;
  for (int y = 0; y < normals_world.rows; ++y) {
    const cv::Vec3f* n = normals_world.ptr<cv::Vec3f>(y);
    const cv::Vec3f* c = linear_rgb.ptr<cv::Vec3f>(y);
    for (int x = 0; x < normals_world.cols; ++x) {
      if (!(n[x][2] > min_normal_z)) continue;
      if (!std::isfinite(c[x][0]) || !std::isfinite(c[x][1]) || !std::isfinite(c[x][2])) continue;
      sum += cv::Vec3d(c[x]);
      ++count;
    }
  }
  if (count == 0) return {NAN, NAN, NAN};
  return cv::Vec3f(sum / static_cast<double>(count));
}

std::vector<HemisphereSample> gather_hemisphere(const std::vector<cv::Point>& pixels, const cv::Mat& depth,
                                                const cv::Mat& normals_world, const cv::Mat& linear_rgb,
                                                const CameraIntrinsics& camera, const Pose& pose,
                                                const VskyConfig& config) {
  check_inputs("gather_hemisphere", depth, normals_world, camera, config);
  if (linear_rgb.type() != CV_32FC3 || linear_rgb.size() != depth.size())
    throw InputError("gather_hemisphere", 0, "linear_rgb must be CV_32FC3 of the depth map's size");
  const Marcher m(depth, camera, pose, config);
  const cv::Vec3f fill = mean_upward_rgb(normals_world, linear_rgb);
  std::vector<HemisphereSample> out(pixels.size());
  const int n = static_cast<int>(pixels.size());
  cv::parallel_for_(
      cv::Range(0, n),
      [&](const cv::Range& r) {
        for (int i = r.start; i < r.end; ++i) {
          const cv::Point p = pixels[static_cast<std::size_t>(i)];
          if (p.x < 0 || p.y < 0 || p.x >= depth.cols || p.y >= depth.rows) continue;
          out[static_cast<std::size_t>(i)] = m.sample(p.x, p.y, normals_world, linear_rgb, fill);
        }
      },
      std::max(1.0, n / 256.0));
  return out;
}

}  // namespace probeless
