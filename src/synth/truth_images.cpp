// The per-pixel truth images (truth/ of truth-v1).
#include "probeless/error.hpp"
#include "probeless/image_file.hpp"
#include "synth/truth_writer.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>

namespace probeless::synth {

namespace fs = std::filesystem;

namespace {

std::string frame_name(int n) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06d.png", n);
  return buf;
}

void write_png(const fs::path& path, const cv::Mat& img) {
  fs::create_directories(path.parent_path());
  probeless::write_png(path, img);
}

void write_rgb_png(const fs::path& path, const cv::Mat& rgb) {
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  write_png(path, bgr);
}

}  // namespace

cv::Mat encode_depth_mm(const cv::Mat& depth_m) {
  cv::Mat out(depth_m.size(), CV_16U);
  for (int y = 0; y < depth_m.rows; ++y)
    for (int x = 0; x < depth_m.cols; ++x) {
      const float z = depth_m.at<float>(y, x);
      out.at<std::uint16_t>(y, x) =
          std::isfinite(z) && z > 0
              ? static_cast<std::uint16_t>(std::min(65535.0, std::max(1.0, std::round(z * 1000.0))))
              : 0;
    }
  return out;
}

cv::Mat encode_normals(const cv::Mat& normals) {
  cv::Mat out(normals.size(), CV_16UC3);
  for (int y = 0; y < normals.rows; ++y)
    for (int x = 0; x < normals.cols; ++x) {
      const cv::Vec3f n = normals.at<cv::Vec3f>(y, x);
      cv::Vec<std::uint16_t, 3> e(0, 0, 0);
      if (std::isfinite(n[0]) && std::isfinite(n[1]) && std::isfinite(n[2]))
        for (int c = 0; c < 3; ++c)
          e[c] =
              static_cast<std::uint16_t>(std::clamp(std::round((n[c] + 1.0) * 0.5 * 65535.0), 0.0, 65535.0));
      out.at<cv::Vec<std::uint16_t, 3>>(y, x) = e;
    }
  return out;
}

void write_truth_frame(const fs::path& dir, int frame, const FrameRender& left, const cv::Mat& shadow_lag_ago,
                       bool has_wet) {
  const fs::path truth = dir / "truth";
  const std::string name = frame_name(frame);
  write_png(truth / "depth_mm" / name, encode_depth_mm(left.depth_m));
  write_rgb_png(truth / "normal" / name, encode_normals(left.normal));
  write_png(truth / "sun_shadow" / name, left.sun_shadow);
  write_png(truth / "occluder" / name, left.occluder);
  if (has_wet) write_png(truth / "wet" / name, left.wet);
  if (!shadow_lag_ago.empty()) {
    // In shadow now, lit lag frames earlier, and not the walker itself now.
    cv::Mat dyn = left.sun_shadow & ~shadow_lag_ago & ~left.occluder;
    write_png(truth / "dynamic_shadow" / name, dyn);
  }
}

void write_truth_static(const fs::path& dir, const StaticView& left, const Scene& scene) {
  const int w = left.camera.width, h = left.camera.height;
  cv::Mat vsky(h, w, CV_16U), ids(h, w, CV_8U);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const StaticPixel& px = left.pixels[static_cast<std::size_t>(y) * w + x];
      const bool surface = px.id != kIdSky;
      vsky.at<std::uint16_t>(y, x) =
          surface ? static_cast<std::uint16_t>(std::clamp(std::round(px.vsky * 65535.0), 0.0, 65535.0)) : 0;
      ids.at<std::uint8_t>(y, x) =
          static_cast<std::uint8_t>(px.wet >= 0 && !scene.wet.empty() ? kIdWetBase + px.wet : px.id);
    }
  write_png(dir / "truth" / "vsky.png", vsky);
  write_png(dir / "truth" / "object_id.png", ids);
}

}  // namespace probeless::synth
