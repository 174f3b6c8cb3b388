// The static scene's mesh and albedo map (section 7 of the estimator's paper).
#include "probeless/scene_model.hpp"

#include "scene_grid.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace probeless {
namespace {

bool finite(const cv::Vec3f& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

// Seen edge-on from the camera: the triangle spans a depth step (or a surface
// too grazing to texture from this view).
bool edge_on(const cv::Vec3f& a, const cv::Vec3f& b, const cv::Vec3f& c, const cv::Vec3d& eye,
             float min_cos) {
  const cv::Vec3f n = (b - a).cross(c - a);
  const cv::Vec3f centre = (a + b + c) / 3.0f;
  const cv::Vec3f view = centre - cv::Vec3f(eye);
  const double len = cv::norm(n) * cv::norm(view);
  return !(len > 0) || std::abs(n.dot(view)) < min_cos * len;
}

void build_mesh(const render::SceneGrid& g, const Pose& pose, const SceneSnapshot& s, float min_cos,
                SceneModel& m) {
  const cv::Mat pts = points_world_from_depth(g.depth, g.camera, pose);
  const int W = g.depth.cols, H = g.depth.rows;
  m.positions_enu.assign(static_cast<std::size_t>(W * H), cv::Vec3f(NAN, NAN, NAN));
  m.normals_enu.assign(m.positions_enu.size(), cv::Vec3f(NAN, NAN, NAN));
  m.uv.resize(m.positions_enu.size());
  for (int i = 0; i < H; ++i)
    for (int j = 0; j < W; ++j) {
      const std::size_t k = static_cast<std::size_t>(i * W + j);
      const cv::Vec3f p = pts.at<cv::Vec3f>(i, j), n = g.normals.at<cv::Vec3f>(i, j);
      if (finite(p) && finite(n)) {
        m.positions_enu[k] = p;
        m.normals_enu[k] = n;
      }
      const int x = j * g.step + g.step / 2, y = i * g.step + g.step / 2;
      m.uv[k] = cv::Vec2f((static_cast<float>(x) + 0.5f) / static_cast<float>(s.depth.cols),
                          (static_cast<float>(y) + 0.5f) / static_cast<float>(s.depth.rows));
    }
  const auto& P = m.positions_enu;
  auto add = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    if (!finite(P[a]) || !finite(P[b]) || !finite(P[c])) return;
    if (edge_on(P[a], P[b], P[c], pose.camera_position_m, min_cos)) return;
    m.indices.insert(m.indices.end(), {a, b, c});
  };
  for (int i = 0; i + 1 < H; ++i)
    for (int j = 0; j + 1 < W; ++j) {
      const auto a = static_cast<std::uint32_t>(i * W + j), b = a + 1, c = a + static_cast<std::uint32_t>(W),
                 d = c + 1;
      // Image y grows downwards, so (a, c, b) winds counter-clockwise as seen by the camera.
      add(a, c, b);
      add(b, c, d);
    }
}

// The albedo at the image's resolution: per cell the estimate divides the
// cell's mean colour; the same ratio (interpolated between cell centres)
// divides each pixel, keeping the texture the mesh grid is too coarse for.
cv::Mat image_albedo(const cv::Mat& A, const cv::Mat& I_grid, const cv::Mat& image, int step) {
  cv::Mat ratio(A.size(), CV_32FC3), valid(A.size(), CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < A.rows; ++y)
    for (int x = 0; x < A.cols; ++x) {
      const cv::Vec3f a = A.at<cv::Vec3f>(y, x), i = I_grid.at<cv::Vec3f>(y, x);
      cv::Vec3f r(0, 0, 0);
      bool ok = finite(a);
      for (int c = 0; c < 3 && ok; ++c) r[c] = i[c] > 1e-6f ? a[c] / i[c] : 0.0f;
      ratio.at<cv::Vec3f>(y, x) = ok ? r : cv::Vec3f(0, 0, 0);
      valid.at<uchar>(y, x) = ok ? 255 : 0;
    }
  const cv::Size covered(A.cols * step, A.rows * step);
  cv::Mat ratio_up, valid_up;
  cv::resize(ratio, ratio_up, covered, 0, 0, cv::INTER_LINEAR);
  cv::resize(valid, valid_up, covered, 0, 0, cv::INTER_NEAREST);
  cv::Mat out(image.size(), CV_32FC3, cv::Scalar::all(NAN));
  for (int y = 0; y < covered.height; ++y)
    for (int x = 0; x < covered.width; ++x) {
      if (!valid_up.at<uchar>(y, x)) continue;
      const cv::Vec3f p = image.at<cv::Vec3f>(y, x), r = ratio_up.at<cv::Vec3f>(y, x);
      out.at<cv::Vec3f>(y, x) = cv::Vec3f(p[0] * r[0], p[1] * r[1], p[2] * r[2]);
    }
  return out;
}

}  // namespace

SceneModel build_scene_model(const SceneSnapshot& s, const Illumination& light, const SceneModelConfig& cfg) {
  const render::SceneGrid g = render::sample_grid(s, cfg.step_px);
  SceneModel m;
  m.frame_index = s.frame_index;
  m.grid_width = g.depth.cols;
  m.grid_height = g.depth.rows;
  m.step_px = cfg.step_px;
  build_mesh(g, s.pose, s, cfg.min_view_cos, m);
  m.sun_visible = light.sun_irradiance[1] > 0 ? sun_visibility(g.depth, g.normals, g.camera, s.pose,
                                                               light.sun_direction_enu, cfg.rays)
                                              : cv::Mat(g.depth.size(), CV_32FC1, cv::Scalar(0));
  // A_0: the image itself (clamped to a plausible albedo), as the paper starts.
  cv::Mat A = cv::min(cv::max(g.linear, 0.0), 1.0);
  const cv::Mat& I = g.linear;
  for (int k = 0; k < cfg.iterations; ++k) {
    const cv::Mat R = render::render_grid(g, s.pose, A, m.sun_visible, light, cfg.bounces, cfg.rays);
    double change = 0;
    long n = 0;
    for (int y = 0; y < A.rows; ++y)
      for (int x = 0; x < A.cols; ++x) {
        const cv::Vec3f r = R.at<cv::Vec3f>(y, x), im = I.at<cv::Vec3f>(y, x);
        cv::Vec3f& a = A.at<cv::Vec3f>(y, x);
        if (!finite(r)) {
          a = cv::Vec3f(NAN, NAN, NAN);
          continue;
        }
        for (int c = 0; c < 3; ++c) {
          // Where the rendering is black (no light reaches), the albedo is unknowable: keep it.
          const float next = r[c] > 1e-6f ? std::clamp(a[c] * im[c] / r[c], 0.0f, cfg.max_albedo) : a[c];
          change += std::abs(next - a[c]) / std::max(1e-3f, next);
          a[c] = next;
        }
        ++n;
      }
    m.albedo_change.push_back(n ? change / (3.0 * static_cast<double>(n)) : 0.0);
  }
  m.albedo = A;
  m.albedo_image = image_albedo(A, I, s.linear_rgb, g.step);
  return m;
}

}  // namespace probeless
