// write_synthetic_recording: the scene, the sun, per-frame lights and poses,
// then each frame rendered for both views, encoded and written with its truth.
#include "probeless/synth.hpp"

#include "probeless/geometry.hpp"
#include "probeless/recording.hpp"
#include "synth/camera.hpp"
#include "synth/image_formation.hpp"
#include "synth/renderer.hpp"
#include "synth/scene.hpp"
#include "synth/sun_setup.hpp"
#include "synth/truth_writer.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>

namespace probeless {

namespace {

using namespace synth;

double saturated_fraction(const cv::Mat& rgb8) {
  std::size_t n = 0;
  for (int y = 0; y < rgb8.rows; ++y)
    for (int x = 0; x < rgb8.cols; ++x) {
      const cv::Vec3b v = rgb8.at<cv::Vec3b>(y, x);
      n += (v[0] == 255 || v[1] == 255 || v[2] == 255) ? 1 : 0;
    }
  return static_cast<double>(n) / static_cast<double>(rgb8.total());
}

// The sun's direction and the sky's radiance and shape; the sun's irradiance
// is set per frame (clouds).
Lighting sky_lighting(const SynthConfig& config, const SunSetup& sun) {
  Lighting light;
  light.sun_present = sun.present;
  light.sun_direction = sun.direction_enu;
  light.L_sky = config.sky_radiance_rgb;
  light.sky = {config.sky_horizon, config.sky_circumsolar, config.sky_circumsolar_power, sun.direction_enu};
  light.sky_horizontal = light.sky.horizontal_factor();
  return light;
}

// Frame i as the camera delivers it: both views exposed by `gain` and
// encoded to 8-bit sRGB with the configured noise, and the rig's readings.
Frame encode_frame(const SynthConfig& config, const Rig& rig, const std::array<FrameRender, 2>& views, int i,
                   double gain, const PanTilt& pt) {
  Frame frame;
  frame.index = i;
  frame.t = config.t_first + std::chrono::round<std::chrono::nanoseconds>(
                                 std::chrono::duration<double>(config.interval_s * i));
  frame.left = encode_srgb8(views[0].radiance, gain, config.noise_sigma_dn, config.seed, i, 0);
  frame.right = encode_srgb8(views[1].radiance, gain, config.noise_sigma_dn, config.seed, i, 1);
  if (config.with_disparity) frame.disparity = disparity_from_depth(views[0].depth_m, rig.camera);
  if (config.pan_tilt) {
    frame.pan_deg = pt.pan_deg;
    frame.tilt_deg = pt.tilt_deg;
  }
  return frame;
}

}  // namespace

void write_synthetic_recording(const std::filesystem::path& dir, const SynthConfig& config) {
  validate_synth_config(config);
  const SunSetup sun = resolve_sun(config);
  const Rig rig = make_rig(config);
  const Scene scene = build_scene(config);
  const int n = config.frames;

  TruthSummary truth;
  truth.config = &config;
  truth.sun = sun;
  truth.rig = rig;
  truth.scene = scene;
  Lighting light = sky_lighting(config, sun);
  truth.sky_horizontal = light.sky_horizontal;
  truth.K = exposure_K(config, sun.present, light.sky_horizontal);
  truth.diff_lag_frames = diff_lag_frames(config.interval_s);
  truth.exposure_factors = per_frame_factors(config.exposure_steps, n);
  truth.sun_factors = per_frame_factors(config.clouds, n);

  const HemispherePatterns patterns(config.sky_samples, 64, config.seed ^ 0x51u);
  const HemispherePatterns occluder_patterns(config.occluder_sky_samples, 64, config.seed ^ 0x0cu);
  truth.sky_samples = patterns.samples();
  truth.occluder_sky_samples = occluder_patterns.samples();
  const RenderOptions options{config.seed, config.white_surfaces,
                              config.interreflection ? config.indirect_samples : 0};

  RecordingWriter writer(dir, rig);
  std::array<std::optional<StaticView>, 2> statics;
  std::vector<cv::Mat> shadows;
  for (int i = 0; i < n; ++i) {
    PanTilt pt;
    cv::Matx33d R = rig.pose.R_world_from_camera;
    if (config.pan_tilt) {
      pt = pan_tilt_at(i, n);
      R = pan_tilt_rotation(rig.pose.R_world_from_camera, pt.pan_deg, pt.tilt_deg);
      truth.pan_tilt.push_back(pt);
    }
    truth.R_world_from_camera.push_back(R);
    const double sun_factor = truth.sun_factors[static_cast<std::size_t>(i)];
    light.E_sun_perp = sun.present ? config.sun_irradiance_rgb * sun_factor : cv::Vec3d(0, 0, 0);

    // The static scene is traced again only when the head has moved.
    std::array<FrameRender, 2> views;
    for (int v = 0; v < 2; ++v) {
      auto& sv = statics[static_cast<std::size_t>(v)];
      if (!sv || sv->camera.R_world_from_camera != R) {
        sv = render_static(scene, make_view(rig, R, v), v, light, patterns, options);
        if (v == 0 && i == 0) write_truth_static(dir, *sv, scene);
      }
      views[static_cast<std::size_t>(v)] =
          render_frame(scene, *sv, light, i, n, patterns, occluder_patterns, options);
    }

    const Frame frame = encode_frame(config, rig, views, i,
                                     truth.K * truth.exposure_factors[static_cast<std::size_t>(i)], pt);
    writer.write(frame);
    truth.saturated_fraction_left.push_back(saturated_fraction(frame.left));

    const int lag = truth.diff_lag_frames;
    shadows.push_back(views[0].sun_shadow);
    write_truth_frame(dir, i, views[0], i >= lag ? shadows[static_cast<std::size_t>(i - lag)] : cv::Mat(),
                      !scene.wet.empty());
    if (config.progress) config.progress(i + 1, n);
  }

  const std::filesystem::path truth_file = dir / "truth.json";
  std::ofstream out(truth_file, std::ios::trunc);
  out << truth_json(truth).dump(2) << "\n";
  if (!out) throw InputError(truth_file.string(), 0, "cannot write");
}

}  // namespace probeless
