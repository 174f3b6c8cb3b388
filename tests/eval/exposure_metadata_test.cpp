// The camera's exposure metadata as the estimator's level, scored by eval: a
// synthetic recording whose camera turns its exposure up (x 1.5625) while a
// cloud thins the sun, with and without its frames carrying exposure_us and
// gain_db. level_tracking_rel_err follows the camera's gain times the true
// light; with the camera's values the level tracks it at least as well.
#include "probeless/eval.hpp"
#include "probeless/pipeline_config.hpp"
#include "probeless/synth.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace probeless {
namespace {

constexpr int kStepFrame = 8;
constexpr double kStep = 1.5625;
constexpr double kBaseExposureUs = 4000;

SynthConfig stepped_scene() {
  SynthConfig c;
  c.width = 320;
  c.height = 240;
  c.frames = 16;
  c.sky_samples = 36;
  c.occluder_sky_samples = 16;
  c.exposure_steps = {{kStepFrame, kStep}};
  c.clouds = {{kStepFrame + 3, 0.7}};
  return c;
}

// Adds the camera's values to every line of dir/frames.jsonl: the exposure
// time carries the step, the gain stays 0 dB.
void add_exposure_metadata(const std::filesystem::path& dir) {
  std::ifstream in(dir / "frames.jsonl");
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(nlohmann::json::parse(line));
  in.close();
  std::ofstream out(dir / "frames.jsonl", std::ios::trunc);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    lines[i]["exposure_us"] = kBaseExposureUs * (static_cast<int>(i) >= kStepFrame ? kStep : 1.0);
    lines[i]["gain_db"] = 0.0;
    out << lines[i].dump() << "\n";
  }
}

double level_tracking(const std::filesystem::path& dir) {
  EvalOptions options;
  options.pipeline = preset_config("balanced");
  options.geometry_every = 1000;
  const nlohmann::json j = evaluate_recording(dir, options);
  EXPECT_TRUE(j["level_tracking_rel_err"].is_number()) << dir;
  return j["level_tracking_rel_err"].is_number() ? j["level_tracking_rel_err"].get<double>() : NAN;
}

TEST(ExposureMetadata, TheCamerasExposureTracksTheLevelAtLeastAsWellAsTheImagesLevel) {
  test::TempDir without, with;
  write_synthetic_recording(without.path(), stepped_scene());
  std::filesystem::copy(
      without.path(), with.path(),
      std::filesystem::copy_options::recursive | std::filesystem::copy_options::overwrite_existing);
  add_exposure_metadata(with.path());
  const double from_image = level_tracking(without.path());
  const double from_camera = level_tracking(with.path());
  std::cout << "level_tracking_rel_err: " << from_image << " from the image's level, " << from_camera
            << " from the camera's exposure\n";
  EXPECT_LE(from_camera, from_image + 1e-9);
  EXPECT_LT(from_camera, 0.05);  // 0.0026 with this revision; 0.37 from the image
}

}  // namespace
}  // namespace probeless
