#include "cli/debug_output.hpp"

#include "probeless/error.hpp"
#include "probeless/shadow.hpp"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace probeless::cli {
namespace {

// value * scale as 16-bit, NaN and non-positive values -> 0.
cv::Mat to_u16(const cv::Mat& values, double scale) {
  cv::Mat out(values.size(), CV_16UC1);
  for (int y = 0; y < values.rows; ++y) {
    const float* in = values.ptr<float>(y);
    auto* o = out.ptr<std::uint16_t>(y);
    for (int x = 0; x < values.cols; ++x) {
      const double v = in[x] * scale;
      o[x] = std::isfinite(v) && v > 0 ? static_cast<std::uint16_t>(std::min(v + 0.5, 65535.0)) : 0;
    }
  }
  return out;
}

// World normals as truth-v1 encodes them: (n + 1) / 2 * 65535 per channel,
// RGB = ENU (BGR on disk), (0, 0, 0) where there is no normal.
cv::Mat normals_u16(const cv::Mat& normals) {
  cv::Mat out(normals.size(), CV_16UC3, cv::Scalar::all(0));
  for (int y = 0; y < normals.rows; ++y) {
    const auto* in = normals.ptr<cv::Vec3f>(y);
    auto* o = out.ptr<cv::Vec3w>(y);
    for (int x = 0; x < normals.cols; ++x) {
      const cv::Vec3f n = in[x];
      if (!(std::isfinite(n[0]) && std::isfinite(n[1]) && std::isfinite(n[2]))) continue;
      for (int c = 0; c < 3; ++c)
        o[x][2 - c] =
            static_cast<std::uint16_t>(std::clamp((n[c] + 1.0f) * 0.5f, 0.0f, 1.0f) * 65535.0f + 0.5f);
    }
  }
  return out;
}

void write(const std::filesystem::path& file, const cv::Mat& image) {
  if (!cv::imwrite(file.string(), image)) throw InputError(file.string(), 0, "cannot write debug image");
}

std::string numbered(const char* stem, std::int64_t index) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_%06lld.png", stem, static_cast<long long>(index));
  return name;
}

}  // namespace

void write_frame_debug(const Pipeline& pipeline, std::int64_t index, const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir.string(), 0, "cannot create debug directory: " + ec.message());
  write_debug_images(pipeline.last_shadows(), dir, index);
  const FrameGeometry& g = pipeline.last_geometry();
  if (!g.disparity.empty()) write(dir / numbered("disparity", index), to_u16(g.disparity, 256.0));
  if (!g.vsky.empty()) write(dir / numbered("vsky", index), to_u16(g.vsky, 65535.0));
  if (!g.normals_world.empty()) write(dir / numbered("normal", index), normals_u16(g.normals_world));
}

}  // namespace probeless::cli
