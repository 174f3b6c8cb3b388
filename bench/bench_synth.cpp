// Speed of the synthetic renderer: the static pass (sky visibility, once per
// view and pose), one frame with the walker, and a whole small recording.
#include "probeless/synth.hpp"
#include "synth/camera.hpp"
#include "synth/renderer.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>

namespace {

using namespace probeless;
using namespace probeless::synth;

struct Setup {
  SynthConfig config;
  Scene scene;
  Rig rig;
  Lighting light;
  explicit Setup(int w, int h) {
    config.width = w;
    config.height = h;
    scene = build_scene(config);
    rig = make_rig(config);
    light.sun_direction = cv::Vec3d(0.6747, -0.4036, 0.6179);
    light.E_sun_perp = config.sun_irradiance_rgb;
    light.L_sky = config.sky_radiance_rgb;
  }
};

void BM_SynthStaticPass(benchmark::State& state) {
  const Setup s(static_cast<int>(state.range(0)), static_cast<int>(state.range(0)) * 3 / 4);
  const HemispherePatterns patterns(256, 64, 1);
  for (auto _ : state) {
    auto sv =
        render_static(s.scene, make_view(s.rig, s.rig.pose.R_world_from_camera, 0), 0, s.light, patterns, {});
    benchmark::DoNotOptimize(sv.pixels.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0) * state.range(0) * 3 / 4);
}
BENCHMARK(BM_SynthStaticPass)->Arg(160)->Arg(640)->Unit(benchmark::kMillisecond);

void BM_SynthFrame(benchmark::State& state) {
  const Setup s(static_cast<int>(state.range(0)), static_cast<int>(state.range(0)) * 3 / 4);
  const HemispherePatterns patterns(256, 64, 1), occ(64, 64, 2);
  const auto sv =
      render_static(s.scene, make_view(s.rig, s.rig.pose.R_world_from_camera, 0), 0, s.light, patterns, {});
  int frame = 0;
  for (auto _ : state) {
    auto f = render_frame(s.scene, sv, s.light, frame++ % 14, 14, patterns, occ, {});
    benchmark::DoNotOptimize(f.radiance.data);
  }
}
BENCHMARK(BM_SynthFrame)->Arg(160)->Arg(640)->Unit(benchmark::kMillisecond);

void BM_SynthDefaultRecording(benchmark::State& state) {
  const auto dir = std::filesystem::temp_directory_path() / "probeless-bench-synth";
  SynthConfig c;  // the CLI's default: 640x480, 14 frames
  c.sun_azimuth_deg = 120.8858;
  c.sun_elevation_deg = 38.1659;
  for (auto _ : state) write_synthetic_recording(dir, c);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_SynthDefaultRecording)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
