#include "cli/debug_output.hpp"

#include "probeless/error.hpp"
#include "probeless/image_file.hpp"
#include "probeless/recording.hpp"
#include "probeless/shadow.hpp"
#include "probeless/synth.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace probeless::cli {
namespace {

// V_sky as truth-v1 stores it: 16-bit V * 65535, 0 where there is none.
cv::Mat encode_vsky(const cv::Mat& vsky) {
  cv::Mat out(vsky.size(), CV_16UC1);
  for (int y = 0; y < vsky.rows; ++y) {
    const float* in = vsky.ptr<float>(y);
    auto* o = out.ptr<std::uint16_t>(y);
    for (int x = 0; x < vsky.cols; ++x) {
      const double v = in[x] * 65535.0;
      o[x] = std::isfinite(v) && v > 0 ? static_cast<std::uint16_t>(std::min(v + 0.5, 65535.0)) : 0;
    }
  }
  return out;
}

void write(const std::filesystem::path& file, const cv::Mat& image) { write_png(file, image); }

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
  if (!g.disparity.empty())
    write(dir / numbered("disparity", index), encode_disparity(g.disparity, DisparityEncoding{}));
  if (!g.vsky.empty()) write(dir / numbered("vsky", index), encode_vsky(g.vsky));
  if (!g.normals_world.empty()) {
    cv::Mat bgr;  // truth-v1's normal encoding, RGB = ENU, BGR on disk
    cv::cvtColor(synth::encode_normals(g.normals_world), bgr, cv::COLOR_RGB2BGR);
    write(dir / numbered("normal", index), bgr);
  }
}

}  // namespace probeless::cli
