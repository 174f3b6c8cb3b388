// The depth-buffer ray marcher: per-pixel hemisphere sums for V, M and G.
#include "hemisphere_marcher.hpp"

#include "probeless/error.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace probeless::hemisphere {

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

void tangent_frame(const cv::Vec3f& n, cv::Vec3f& t1, cv::Vec3f& t2) {
  const float s = std::copysign(1.0f, n[2]);
  const float a = -1.0f / (s + n[2]);
  const float b = n[0] * n[1] * a;
  t1 = cv::Vec3f(1.0f + s * n[0] * n[0] * a, s * b, -s * n[0]);
  t2 = cv::Vec3f(b, s + n[1] * n[1] * a, -n[1]);
}

PointRays::PointRays(int x, int y, float z, const cv::Vec3f& nw, float fx, float fy, float cx, float cy,
                     const cv::Matx33f& R_cw, float start_offset_m) {
  if (!(std::isfinite(z) && z > 0) || !std::isfinite(nw[0]) || !std::isfinite(nw[1]) || !std::isfinite(nw[2]))
    return;
  const float len = std::sqrt(nw.dot(nw));
  if (!(len > 0.5f)) return;
  n = nw / len;
  const cv::Vec3f xc((static_cast<float>(x) - cx) * z / fx, (static_cast<float>(y) - cy) * z / fy, z);
  o = xc + start_offset_m * (R_cw * n);
  tangent_frame(n, t1, t2);
  c1 = R_cw * t1;
  c2 = R_cw * t2;
  cn = R_cw * n;
  valid = true;
}

Marcher::Marcher(const cv::Mat& depth, const CameraIntrinsics& camera, const Pose& pose,
                 const VskyConfig& config, const cv::Mat& occluder_thickness_m, const cv::Mat& normals_world)
    : depth_(depth),
      occluder_m_(occluder_thickness_m),
      normals_(normals_world),
      fx_(static_cast<float>(camera.fx)),
      fy_(static_cast<float>(camera.fy)),
      cx_(static_cast<float>(camera.cx)),
      cy_(static_cast<float>(camera.cy)),
      R_cw_(cv::Matx33f(pose.R_world_from_camera).t()),
      cfg_(config) {
  const int steps = std::max(1, cfg_.steps);
  const float t0 = std::max(1e-3f, cfg_.min_distance_m), t1 = std::max(t0, cfg_.max_distance_m);
  for (int k = 0; k < steps; ++k)
    t_.push_back(steps == 1 ? t0
                            : t0 * std::pow(t1 / t0, static_cast<float>(k) / static_cast<float>(steps - 1)));
  local_dirs_ = cosine_directions(std::max(1, cfg_.directions));
  if (cfg_.noise_sigmas > 0) noise_margin_m_ = depth_noise_m(depth) * cfg_.noise_sigmas;
  back_face_sin_ = static_cast<float>(std::sin(cfg_.back_face_margin_deg * std::numbers::pi / 180.0));
}

bool Marcher::back_face(int u, int v, const cv::Vec3f& d) const {
  if (normals_.empty()) return false;
  const cv::Vec3f n = normals_.ptr<cv::Vec3f>(v)[u];
  // n is in the world frame, d in the camera's: n.(R_wc d) = (R_cw n).d.
  const float along = (R_cw_ * n).dot(d);
  return std::isfinite(along) && along > back_face_sin_ * std::sqrt(n.dot(n));
}

namespace {

// Mean over a 5x5 window of |second difference| along one axis, NaN-aware:
// each valid difference e = q[-1] - 2 q[0] + q[+1] of iid noise has
// E|e| = sqrt(6) sigma_q sqrt(2/pi), so the result is sigma_q.
cv::Mat second_difference_sigma(const cv::Mat& q, int dx, int dy) {
  cv::Mat sum(q.size(), CV_32F, cv::Scalar(0)), count(q.size(), CV_32F, cv::Scalar(0));
  for (int y = dy; y < q.rows - dy; ++y)
    for (int x = dx; x < q.cols - dx; ++x) {
      const float e = q.at<float>(y - dy, x - dx) - 2 * q.at<float>(y, x) + q.at<float>(y + dy, x + dx);
      if (!std::isfinite(e)) continue;
      sum.at<float>(y, x) = std::abs(e);
      count.at<float>(y, x) = 1;
    }
  cv::boxFilter(sum, sum, CV_32F, cv::Size(5, 5), cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
  cv::boxFilter(count, count, CV_32F, cv::Size(5, 5), cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
  const float to_sigma = static_cast<float>(std::sqrt(std::numbers::pi / 2.0) / std::sqrt(6.0));
  cv::Mat out(q.size(), CV_32F);
  for (int y = 0; y < q.rows; ++y)
    for (int x = 0; x < q.cols; ++x) {
      const float c = count.at<float>(y, x);
      out.at<float>(y, x) = c >= 3 ? to_sigma * sum.at<float>(y, x) / c : NAN;
    }
  return out;
}

}  // namespace

cv::Mat depth_noise_m(const cv::Mat& depth) {
  cv::Mat q(depth.size(), CV_32F);
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) {
      const float z = depth.at<float>(y, x);
      q.at<float>(y, x) = std::isfinite(z) && z > 0 ? 1.0f / z : NAN;
    }
  const cv::Mat h = second_difference_sigma(q, 1, 0), v = second_difference_sigma(q, 0, 1);
  cv::Mat out(depth.size(), CV_32F);
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) {
      const float a = h.at<float>(y, x), b = v.at<float>(y, x), z = depth.at<float>(y, x);
      const float s = std::isfinite(a) && std::isfinite(b) ? std::min(a, b) : (std::isfinite(a) ? a : b);
      out.at<float>(y, x) = s * z * z;  // sigma_Z = Z^2 sigma_q
    }
  return out;
}

TileGrid::TileGrid(cv::Size map) {
  auto count = [&](int shift) {
    return ((map.width + (1 << shift) - 1) >> shift) * ((map.height + (1 << shift) - 1) >> shift);
  };
  while (count(shift_) > kMaxTiles) ++shift_;
  cols_ = (map.width + (1 << shift_) - 1) >> shift_;
  words_ = (count(shift_) + 63) / 64;
}

bool overlap(const std::uint64_t* a, const std::uint64_t* b, int words) {
  for (int i = 0; i < words; ++i)
    if (a[i] & b[i]) return true;
  return false;
}

RayEnd Marcher::march(const cv::Vec3f& o, const cv::Vec3f& d, const TileGrid* tiles,
                      std::uint64_t* read) const {
  const cv::Size map = depth_.size();
  // The maps' rows read directly: a march is a few multiplies a step, and
  // Mat::empty() and Mat::ptr() per step were a tenth of it.
  const std::uint8_t* const depth_rows = depth_.data;
  const std::size_t depth_step = depth_.step[0];
  const std::uint8_t* const margin_rows = noise_margin_m_.empty() ? nullptr : noise_margin_m_.data;
  const std::size_t margin_step = noise_margin_m_.step[0];
  float prev_behind = -1.0f, prev_D = NAN, prev_z = o[2];
  RayEnd end;
  for (const float tk : t_) {
    float uf = 0, vf = 0;
    if (!project_step(o, d, tk, fx_, fy_, cx_, cy_, map, uf, vf))
      return end;  // behind the camera or out of view
    const float pz = o[2] + tk * d[2];
    const int u = static_cast<int>(uf + 0.5f), v = static_cast<int>(vf + 0.5f);
    const float D = reinterpret_cast<const float*>(depth_rows + static_cast<std::size_t>(v) * depth_step)[u];
    if (read) tiles->set(read, u, v);
    if (std::isfinite(D)) {
      // Depth noise: a step less than the margin behind the surface is on it
      // (grazing rays over noisy ground must not hit the ground they start on).
      // The margin is at least the depth noise measured at this pixel (noise_sigmas).
      float margin = cfg_.noise_margin_rel * D;
      if (margin_rows != nullptr) {
        const float m =
            reinterpret_cast<const float*>(margin_rows + static_cast<std::size_t>(v) * margin_step)[u];
        if (m > margin) margin = m;
      }
      const float behind = pz - D - margin;
      const float thick = cfg_.thickness_m + cfg_.relative_thickness * D;
      // Behind the surface within its assumed thickness, or crossed it since
      // the last step on a continuous surface (through a face, not past a
      // silhouette: the seen depth changed no more than the ray's own depth).
      const bool crossed =
          prev_behind <= 0 && std::isfinite(prev_D) && std::abs(D - prev_D) <= std::abs(pz - prev_z) + thick;
      if (behind > 0 && (behind <= thick || crossed)) {
        // On the occluder only within its own extent (or through its front
        // since the last step): a depth map shows its front, and a thin body
        // (a person) is not as deep as `thick`.
        const float extent = occluder_m_.empty() ? 0.0f : occluder_m_.ptr<float>(v)[u];
        const bool occluder = extent > 0 && (behind <= extent || crossed);
        if (!end.blocked) {
          end.blocked = true;
          end.blocked_on_occluder = occluder;
        }
        // Within the occluder's own extent the ray is inside a solid body
        // whose far side the map does not show: a hit, whatever the face.
        if (occluder || !back_face(u, v, d)) {
          end.hit = true;
          end.x = u;
          end.y = v;
          end.on_occluder = occluder;
          return end;
        }
        // A back face: no surface for this ray. The steps behind it read as
        // behind a surface, not as having crossed one.
      }
      prev_behind = behind;
    } else {
      prev_behind = -1.0f;
    }
    prev_D = D;
    prev_z = pz;
  }
  return end;
}

HemisphereSample Marcher::sample(int x, int y, const cv::Vec3f& nw, const cv::Mat& rgb, const cv::Vec3f& fill,
                                 const TileGrid* tiles, std::uint64_t* read) const {
  HemisphereSample out;
  const PointRays rays(x, y, depth_.ptr<float>(y)[x], nw, fx_, fy_, cx_, cy_, R_cw_, cfg_.start_offset_m);
  if (!rays.valid) return out;
  const cv::Vec3f &n = rays.n, &o = rays.o;

  int n_sky = 0, n_sky_vis = 0, n_sky_hit = 0, n_sky_occluder = 0, n_gnd = 0, n_gnd_hit = 0;
  double dz_sky = 0, dz_vis = 0;
  cv::Vec3d g_sky(0, 0, 0), g_gnd(0, 0, 0);
  bool fill_needed = false;
  const bool colour = !rgb.empty();
  const bool sky_front = cfg_.sky_front_faces_only;
  for (const cv::Vec3f& l : local_dirs_) {
    const float dz = rays.up(l);
    const RayEnd end = march(o, rays.direction(l), tiles, read);
    cv::Vec3f c = fill;
    if (end.hit && colour) {
      const cv::Vec3f p = rgb.ptr<cv::Vec3f>(end.y)[end.x];
      if (std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])) c = p;
    }
    if (dz > 0) {
      // Above the horizon: open = sky (V, M); a hit brings the surface's light
      // (G, from a front face only; V and M see the first surface of either
      // face unless sky_front_faces_only).
      ++n_sky;
      dz_sky += dz;
      if (!(sky_front ? end.hit : end.blocked)) {
        ++n_sky_vis;
        dz_vis += dz;
      } else if (sky_front ? end.on_occluder : end.blocked_on_occluder) {
        ++n_sky_occluder;
      }
      if (end.hit) {
        ++n_sky_hit;
        if (colour) g_sky += cv::Vec3d(c);
      }
    } else {
      // Below the horizon every direction meets a surface: seen, or unseen ground (fill).
      ++n_gnd;
      if (end.hit)
        ++n_gnd_hit;
      else
        fill_needed = true;
      if (colour) g_gnd += cv::Vec3d(c);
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
  if (!occluder_m_.empty())
    out.occluder_sky = static_cast<float>(v_open * n_sky_occluder / std::max(1, n_sky));
  out.hit_fraction = static_cast<float>((n_sky > 0 ? v_open * n_sky_hit / n_sky : 0.0) +
                                        (n_gnd > 0 ? (1.0 - v_open) * n_gnd_hit / n_gnd : 0.0));
  if (colour) {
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

void check_inputs(const char* where, const cv::Mat& depth, const cv::Mat& normals,
                  const CameraIntrinsics& cam, const VskyConfig& cfg) {
  if (depth.empty() || depth.type() != CV_32FC1)
    throw InputError(where, 0, "depth must be a non-empty CV_32FC1 map");
  if (normals.type() != CV_32FC3 || normals.size() != depth.size())
    throw InputError(where, 0, "normals_world must be CV_32FC3 of the depth map's size");
  if (!(cam.fx > 0) || !(cam.fy > 0)) throw InputError(where, 0, "fx and fy must be positive");
  if (cfg.directions < 1 || cfg.steps < 1 || cfg.dense_stride < 1)
    throw InputError(where, 0,
                     "directions, steps and dense_stride must be positive (got " +
                         std::to_string(cfg.directions) + ", " + std::to_string(cfg.steps) + ", " +
                         std::to_string(cfg.dense_stride) + ")");
  if (!std::isfinite(cfg.max_distance_m) || !std::isfinite(cfg.min_distance_m) ||
      !std::isfinite(cfg.thickness_m) || !std::isfinite(cfg.relative_thickness) ||
      !std::isfinite(cfg.start_offset_m) || !std::isfinite(cfg.noise_margin_rel) ||
      !std::isfinite(cfg.noise_sigmas))
    throw InputError(where, 0, "VskyConfig distances must be finite");
  if (!(cfg.back_face_margin_deg >= 0 && cfg.back_face_margin_deg < 90))
    throw InputError(where, 0,
                     "back_face_margin_deg must lie in [0, 90) degrees (got " +
                         std::to_string(cfg.back_face_margin_deg) + ")");
}

}  // namespace probeless::hemisphere
