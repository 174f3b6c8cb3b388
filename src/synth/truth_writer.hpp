// Ground truth of a synthetic recording, truth-v1 (docs/truth.md describes the
// format; key names and encodings follow the public recordings'): truth.json
// and the per-pixel images of truth/, all for the LEFT camera.
#pragma once

#include "probeless/rig.hpp"
#include "probeless/synth.hpp"
#include "synth/renderer.hpp"
#include "synth/scene.hpp"
#include "synth/sun_setup.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <vector>

namespace probeless::synth {

// What truth.json says, gathered by the renderer.
struct TruthSummary {
  const SynthConfig* config = nullptr;
  SunSetup sun;
  Rig rig;
  Scene scene;
  double K = 1;
  double sky_horizontal = 1;  // SkyShape::horizontal_factor(): E_sky_up = pi L_sky * this
  int sky_samples = 0;
  int occluder_sky_samples = 0;
  int diff_lag_frames = 1;
  std::vector<double> exposure_factors;          // per frame
  std::vector<double> sun_factors;               // per frame (clouds)
  std::vector<cv::Matx33d> R_world_from_camera;  // left camera per frame
  std::vector<PanTilt> pan_tilt;                 // per frame, when pan_tilt
  std::vector<double> saturated_fraction_left;   // per frame
};

// round(0.5 s / interval), at least 1.
int diff_lag_frames(double interval_s);

nlohmann::json truth_json(const TruthSummary& truth);

// truth/depth_mm, normal, sun_shadow, occluder, wet (when the scene has wet
// patches) and, for frame >= lag, dynamic_shadow. `shadow_lag_ago` is the
// sun_shadow map of frame - lag (empty before that).
void write_truth_frame(const std::filesystem::path& dir, int frame, const FrameRender& left,
                       const cv::Mat& shadow_lag_ago, bool has_wet);

// truth/vsky.png and truth/object_id.png of the static scene at frame 0.
void write_truth_static(const std::filesystem::path& dir, const StaticView& left, const Scene& scene);

}  // namespace probeless::synth
