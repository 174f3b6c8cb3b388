#include "probeless/shadow.hpp"

#include "probeless/image_file.hpp"

#include <array>
#include <cstdio>

namespace probeless {

namespace {

// BGR (as written to disk) per ShadowPixelClass.
constexpr std::array<std::array<std::uint8_t, 3>, kShadowPixelClassCount> kClassColours = {{
    {0, 0, 0},        // unchanged: black
    {128, 128, 128},  // moving: grey
    {255, 0, 255},    // unusable: magenta
    {0, 255, 255},    // brightened: yellow
    {255, 255, 0},    // grey (wet): cyan
    {0, 0, 255},      // off direction: red
    {255, 0, 0},      // isolated: blue
    {0, 255, 0},      // verified: green
    {0, 128, 255},    // off ratio: orange
    {128, 0, 128},    // penumbra: purple
    {0, 64, 128},     // no umbra (overcast): brown
    {255, 128, 255},  // non-Lambertian (saturated, views disagree): pink
}};

}  // namespace

void write_debug_images(const ShadowFrameResult& result, const std::filesystem::path& dir,
                        std::int64_t index) {
  if (!result.compared) return;  // nothing to show for a skipped frame
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir.string(), 0, "cannot create debug image directory: " + ec.message());
  char stem[48];
  std::snprintf(stem, sizeof stem, "shadow_%06lld_", static_cast<long long>(index));
  write_png(dir / (std::string(stem) + "verified.png"), result.verified);
  write_png(dir / (std::string(stem) + "moving.png"), result.moving);
  write_png(dir / (std::string(stem) + "candidates.png"), result.candidates);
  cv::Mat classes(result.classification.size(), CV_8UC3);
  for (int y = 0; y < classes.rows; ++y) {
    const auto* in = result.classification.ptr<std::uint8_t>(y);
    auto* out = classes.ptr<cv::Vec3b>(y);
    for (int x = 0; x < classes.cols; ++x) {
      const auto& c = kClassColours[in[x] < kClassColours.size() ? in[x] : 0];
      out[x] = cv::Vec3b(c[0], c[1], c[2]);
    }
  }
  write_png(dir / (std::string(stem) + "classes.png"), classes);
}

}  // namespace probeless
