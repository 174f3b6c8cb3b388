#include "scene_grid.hpp"

#include "probeless/error.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numbers>

namespace probeless::render {
namespace {

void check(bool ok, const std::string& what) {
  if (!ok) throw InputError("scene model", 0, what);
}

// Direct irradiance of each vertex: open sky by V_sky plus the sun where seen.
cv::Mat direct_irradiance(const SceneGrid& g, const cv::Mat& sun_visible, const Illumination& light) {
  cv::Mat D(g.depth.size(), CV_32FC3, cv::Scalar::all(NAN));
  const cv::Vec3d s = light.sun_direction_enu;
  for (int y = 0; y < D.rows; ++y)
    for (int x = 0; x < D.cols; ++x) {
      const cv::Vec3f n = g.normals.at<cv::Vec3f>(y, x);
      const float v = g.vsky.at<float>(y, x);
      if (!std::isfinite(n[0]) || !std::isfinite(g.depth.at<float>(y, x))) continue;
      const double V = std::isfinite(v) ? v : 0.0;
      const float vis = sun_visible.at<float>(y, x);
      const double cos_sun =
          std::max(0.0, n[0] * s[0] + n[1] * s[1] + n[2] * s[2]) * (vis > 0.5f ? 1.0 : 0.0);
      cv::Vec3f d;
      for (int c = 0; c < 3; ++c)
        d[c] = static_cast<float>(light.sky_irradiance[c] * V + light.sun_irradiance[c] * cos_sun);
      D.at<cv::Vec3f>(y, x) = d;
    }
  return D;
}

}  // namespace

SceneGrid sample_grid(const SceneSnapshot& s, int step) {
  check(step >= 1, "step_px must be at least 1");
  check(!s.depth.empty() && s.depth.type() == CV_32FC1, "the snapshot has no CV_32FC1 depth");
  const cv::Size size = s.depth.size();
  check(s.normals_world.type() == CV_32FC3 && s.normals_world.size() == size,
        "normals_world must be CV_32FC3 of the depth's size");
  check(s.vsky.type() == CV_32FC1 && s.vsky.size() == size, "vsky must be CV_32FC1 of the depth's size");
  check(s.linear_rgb.type() == CV_32FC3 && s.linear_rgb.size() == size,
        "linear_rgb must be CV_32FC3 of the depth's size");
  SceneGrid g;
  g.step = step;
  const int W = size.width / step, H = size.height / step;
  check(W >= 2 && H >= 2, "the image is too small for step_px " + std::to_string(step));
  g.camera = s.camera;
  g.camera.width = W;
  g.camera.height = H;
  const double half = step / 2;
  g.camera.fx = s.camera.fx / step;
  g.camera.fy = s.camera.fy / step;
  g.camera.cx = (s.camera.cx - half) / step;
  g.camera.cy = (s.camera.cy - half) / step;
  g.depth.create(H, W, CV_32FC1);
  g.normals.create(H, W, CV_32FC3);
  g.vsky.create(H, W, CV_32FC1);
  for (int i = 0; i < H; ++i)
    for (int j = 0; j < W; ++j) {
      const int y = i * step + step / 2, x = j * step + step / 2;
      g.depth.at<float>(i, j) = s.depth.at<float>(y, x);
      g.normals.at<cv::Vec3f>(i, j) = s.normals_world.at<cv::Vec3f>(y, x);
      g.vsky.at<float>(i, j) = s.vsky.at<float>(y, x);
    }
  cv::resize(s.linear_rgb(cv::Rect(0, 0, W * step, H * step)), g.linear, cv::Size(W, H), 0, 0,
             cv::INTER_AREA);
  return g;
}

cv::Mat render_grid(const SceneGrid& g, const Pose& pose, const cv::Mat& albedo, const cv::Mat& sun_visible,
                    const Illumination& light, int bounces, const VskyConfig& rays) {
  const cv::Mat D = direct_irradiance(g, sun_visible, light);
  cv::Mat lit = albedo.mul(D) / std::numbers::pi;  // no bounce yet
  std::vector<cv::Point> pixels;
  for (int y = 0; y < D.rows; ++y)
    for (int x = 0; x < D.cols; ++x)
      if (std::isfinite(D.at<cv::Vec3f>(y, x)[0])) pixels.emplace_back(x, y);
  for (int b = 0; b < bounces; ++b) {
    const auto samples = gather_hemisphere(pixels, g.depth, g.normals, lit, g.camera, pose, rays);
    cv::Mat next(D.size(), CV_32FC3, cv::Scalar::all(NAN));
    for (std::size_t k = 0; k < pixels.size(); ++k) {
      const cv::Point p = pixels[k];
      cv::Vec3f G = samples[k].indirect;
      for (int c = 0; c < 3; ++c)
        if (!std::isfinite(G[c])) G[c] = 0;
      const cv::Vec3f a = albedo.at<cv::Vec3f>(p), d = D.at<cv::Vec3f>(p);
      next.at<cv::Vec3f>(p) = cv::Vec3f(a[0] * (d[0] + G[0]), a[1] * (d[1] + G[1]), a[2] * (d[2] + G[2])) /
                              static_cast<float>(std::numbers::pi);
    }
    lit = next;
  }
  return lit;
}

}  // namespace probeless::render
