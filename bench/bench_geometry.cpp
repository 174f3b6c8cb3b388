// Micro-benchmarks of the geometry stage at 640x480 on a synthetic ground-and-wall scene.
#include "probeless/geometry.hpp"
#include "probeless/mat_pool.hpp"
#include "probeless/pipeline_config.hpp"
#include "probeless/recording.hpp"
#include "probeless/stage_configs.hpp"

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <malloc.h>
#include <sys/resource.h>

#include <cmath>
#include <filesystem>
#include <optional>

#include "build_paths.hpp"

namespace {

using namespace probeless;

struct Scene {
  CameraIntrinsics cam;
  Pose pose;
  cv::Mat left, right, depth, normals, rgb;
  std::vector<cv::Point> pixels;
  Scene() {
    cam.width = 640;
    cam.height = 480;
    cam.fx = cam.fy = 492.76;
    cam.cx = 319.5;
    cam.cy = 239.5;
    cam.baseline_m = 0.12;
    const double p = 27 * CV_PI / 180;
    const cv::Vec3d x(1, 0, 0), z(0, std::cos(p), -std::sin(p)), y = z.cross(x);
    pose.R_world_from_camera = cv::Matx33d(x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]);
    pose.camera_position_m = {0, 0, 2.4};
    depth = cv::Mat(480, 640, CV_32F);
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u) {
        const cv::Vec3d d =
            pose.R_world_from_camera * cv::Vec3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1);
        double t = d[2] < 0 ? -2.4 / d[2] : 1e9;
        if (d[1] > 0) t = std::min(t, 7.0 / d[1]);  // wall 7 m north
        depth.at<float>(v, u) = static_cast<float>(t);
      }
    normals = estimate_normals(depth, cam, pose);
    rgb = cv::Mat(480, 640, CV_32FC3, cv::Scalar(0.2, 0.2, 0.2));
    // Textured stereo pair with the scene's disparity.
    cv::Mat tex(480, 720, CV_8U);
    cv::RNG(1).fill(tex, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(tex, tex, cv::Size(0, 0), 1.0);
    cv::Mat mapx(480, 640, CV_32F), mapy(480, 640, CV_32F), r;
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u) {
        mapx.at<float>(v, u) = static_cast<float>(u + cam.fx * cam.baseline_m / depth.at<float>(v, u));
        mapy.at<float>(v, u) = static_cast<float>(v);
      }
    cv::cvtColor(tex(cv::Rect(0, 0, 640, 480)), left, cv::COLOR_GRAY2RGB);
    cv::remap(tex, r, mapx, mapy, cv::INTER_LINEAR);
    cv::cvtColor(r, right, cv::COLOR_GRAY2RGB);
    for (int i = 0; i < 2000; ++i) pixels.emplace_back(40 + (i * 37) % 560, 260 + (i * 13) % 200);
  }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

void BM_Disparity(benchmark::State& state, DisparityConfig cfg) {
  const Scene& s = scene();
  for (auto _ : state) benchmark::DoNotOptimize(compute_disparity(s.left, s.right, cfg));
}
DisparityConfig with_wls(DisparityConfig c) {
  c.wls = true;
  return c;
}
DisparityConfig method(DisparityConfig::Method m) {
  DisparityConfig c = DisparityConfig::accurate();
  c.method = m;
  return c;
}
BENCHMARK_CAPTURE(BM_Disparity, fast_BM_half, DisparityConfig::fast())->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Disparity, fast_BM_half_wls, with_wls(DisparityConfig::fast()))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Disparity, balanced_BM_full, DisparityConfig::balanced())->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Disparity, accurate_SGBM_full, DisparityConfig::accurate())
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Disparity, accurate_SGBM_full_wls, with_wls(DisparityConfig::accurate()))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Disparity, SGBM_HH_full, method(DisparityConfig::Method::SGBM_HH))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Disparity, SGBM_3WAY_full, method(DisparityConfig::Method::SGBM_3WAY))
    ->Unit(benchmark::kMillisecond);

void BM_DepthAndPoints(benchmark::State& state) {
  const Scene& s = scene();
  const cv::Mat disp = s.cam.fx * s.cam.baseline_m / s.depth;
  for (auto _ : state) {
    const cv::Mat d = depth_from_disparity(disp, s.cam);
    benchmark::DoNotOptimize(points_world_from_depth(d, s.cam, s.pose));
  }
}
BENCHMARK(BM_DepthAndPoints)->Unit(benchmark::kMillisecond);

void BM_Normals(benchmark::State& state) {
  const Scene& s = scene();
  NormalConfig c;
  c.max_radius = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(estimate_normals(s.depth, s.cam, s.pose, c));
}
BENCHMARK(BM_Normals)->Arg(8)->Arg(64)->Unit(benchmark::kMillisecond);

// The frame's normals against the static scene's (the pipeline's case): the
// static depth with a person-sized patch of nearer depth standing on the
// ground (range(1) per mille of the pixels: 30 = 3 %, a walker at 8-10 m,
// the fraction of changed pixels on the kiosk recordings), and the
// static-scene depth moved by stereo-like noise below the reuse tolerance;
// range(1) = -1: no reference, the full fit. Process CPU over all threads.
void BM_NormalsWithReference(benchmark::State& state) {
  const Scene& s = scene();
  NormalConfig c;
  c.max_radius = static_cast<int>(state.range(0));
  const cv::Mat reference_normals = estimate_normals(s.depth, s.cam, s.pose, c);
  cv::Mat depth = s.depth.clone();
  cv::Mat noise(depth.size(), CV_32F);
  cv::RNG(3).fill(noise, cv::RNG::UNIFORM, -0.1, 0.1);  // disparity px
  const double k = s.cam.fx * s.cam.baseline_m;
  depth = k / (k / depth + noise);
  const double area =
      static_cast<double>(depth.total()) * static_cast<double>(std::max<int64_t>(0, state.range(1))) / 1000.0;
  const int width = std::max(1, static_cast<int>(std::sqrt(area / 2.5)));
  const int height = std::min(depth.rows - 10, static_cast<int>(area / width));
  if (height > 0) depth(cv::Rect(300, 400 - height, width, height)).setTo(5.0f);
  const NormalReference reference =
      state.range(1) < 0 ? NormalReference{} : NormalReference{s.depth, reference_normals};
  std::size_t fitted = 0;
  for (auto _ : state) {
    const NormalEstimate e = estimate_normals(depth, s.cam, s.pose, c, reference);
    fitted = e.fitted_px;
    benchmark::DoNotOptimize(e.normals_world.data);
  }
  state.counters["fitted_pct"] = 100.0 * static_cast<double>(fitted) / static_cast<double>(depth.total());
}
BENCHMARK(BM_NormalsWithReference)
    ->Args({64, -1})
    ->Args({64, 0})
    ->Args({64, 30})
    ->Args({64, 100})
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

// A frame's normals as the pipeline fits them: on the SGBM depth of a frame
// of the public demo recording (its stereo noise decides how many cells are
// uniform, how many scales are fitted and how many pixels need a local fit;
// the synthetic scene above is noise-free). range(0): preset (0 fast, 1
// balanced, 2 accurate). Skipped when ../shared/data/courtyard-demo is not
// beside the repository. Process CPU over all threads.
void BM_NormalsOnDemoStereo(benchmark::State& state) {
  const std::filesystem::path demo =
      probeless::test::source_dir() / ".." / "shared" / "data" / "courtyard-demo";
  if (!std::filesystem::exists(demo / "recording.json"))
    return state.SkipWithError("courtyard-demo not present");
  const char* presets[] = {"fast", "balanced", "accurate"};
  const PipelineConfig config = preset_config(presets[state.range(0)]);
  const RecordingReader reader(demo);
  const Frame frame = reader.load(std::min<std::size_t>(6, reader.size() - 1));
  const Rig& rig = reader.rig();
  const cv::Mat depth =
      depth_from_disparity(compute_disparity(frame.left, frame.right, disparity_config(config)), rig.camera);
  const NormalConfig normals = normal_config(config);
  for (auto _ : state) benchmark::DoNotOptimize(estimate_normals(depth, rig.camera, rig.pose, normals).data);
}
BENCHMARK(BM_NormalsOnDemoStereo)->DenseRange(0, 2)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);

// Minor page faults of this process so far (first touches of fresh pages).
double minor_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_minflt);
}

// Frame 6 of the public demo recording and the preset range(0) selects (0
// fast, 1 balanced, 2 accurate); nullopt when the recording is not beside
// the repository.
struct DemoFrame {
  Frame frame;
  Rig rig;
  PipelineConfig config;
};
// Also fixes glibc's mmap threshold at 128 kB as a Pipeline does
// (bound_heap_growth, pipeline.cpp), so that a fresh map larger than that is
// a fresh mapping whose pages fault in, as in the pipeline (for every
// benchmark after this one in the same process too).
std::optional<DemoFrame> demo_frame(int preset) {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 128 * 1024);
#endif
  const std::filesystem::path demo =
      probeless::test::source_dir() / ".." / "shared" / "data" / "courtyard-demo";
  if (!std::filesystem::exists(demo / "recording.json")) return std::nullopt;
  const char* presets[] = {"fast", "balanced", "accurate"};
  const RecordingReader reader(demo);
  return DemoFrame{reader.load(std::min<std::size_t>(6, reader.size() - 1)), reader.rig(),
                   preset_config(presets[preset])};
}

// The pipeline's per-frame disparity of a demo frame (the preset's matcher
// at the pipeline's 96 px search). Counter: minor page faults per call.
void BM_DisparityOnDemo(benchmark::State& state) {
  const std::optional<DemoFrame> d = demo_frame(static_cast<int>(state.range(0)));
  if (!d) return state.SkipWithError("courtyard-demo not present");
  const DisparityConfig config = disparity_config(d->config);
  benchmark::DoNotOptimize(compute_disparity(d->frame.left, d->frame.right, config).data);  // warm-up
  const double before = minor_faults();
  for (auto _ : state)
    benchmark::DoNotOptimize(compute_disparity(d->frame.left, d->frame.right, config).data);
  state.counters["faults"] = (minor_faults() - before) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_DisparityOnDemo)->DenseRange(0, 2)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);

// The pipeline's "geometry" stage on a demo frame's disparity: depth and
// normals into buffers recycled through a MatPool, as prepare_stages does
// (the frame's maps are let go before the next call, as a finished frame's
// are). Counter: minor page faults per call.
void BM_GeometryStageOnDemo(benchmark::State& state) {
  const std::optional<DemoFrame> d = demo_frame(static_cast<int>(state.range(0)));
  if (!d) return state.SkipWithError("courtyard-demo not present");
  const cv::Mat disparity = compute_disparity(d->frame.left, d->frame.right, disparity_config(d->config));
  const NormalConfig normals = normal_config(d->config);
  MatPool pool(8);
  const auto stage = [&] {
    const cv::Mat depth = depth_from_disparity(disparity, d->rig.camera, pool.take(disparity.size(), CV_32F));
    const cv::Mat n =
        estimate_normals(depth, d->rig.camera, d->rig.pose, normals, pool.take(depth.size(), CV_32FC3));
    benchmark::DoNotOptimize(n.data);
  };
  stage();  // warm-up: the pool's buffers and the fit's scratch
  const double before = minor_faults();
  for (auto _ : state) stage();
  state.counters["faults"] = (minor_faults() - before) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_GeometryStageOnDemo)->DenseRange(0, 2)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);

// CPU time over all threads (MeasureProcessCPUTime): the marchers run in parallel.
// range(2) = 1: the fill colour is computed once by the caller (as the pipeline can).
void BM_GatherHemisphere(benchmark::State& state) {
  const Scene& s = scene();
  VskyConfig c;
  c.directions = static_cast<int>(state.range(0));
  c.steps = static_cast<int>(state.range(1));
  std::optional<cv::Vec3f> fill;
  if (state.range(2)) fill = mean_upward_rgb(s.normals, s.rgb);
  for (auto _ : state)
    benchmark::DoNotOptimize(gather_hemisphere(s.pixels, s.depth, s.normals, s.rgb, s.cam, s.pose, c, fill));
}
BENCHMARK(BM_GatherHemisphere)
    ->Args({32, 12, 0})
    ->Args({32, 12, 1})
    ->Args({32, 24, 1})
    ->Args({32, 48, 1})
    ->Args({16, 12, 1})
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

void BM_MeanUpwardRgb(benchmark::State& state) {
  const Scene& s = scene();
  for (auto _ : state) benchmark::DoNotOptimize(mean_upward_rgb(s.normals, s.rgb));
}
BENCHMARK(BM_MeanUpwardRgb)->Unit(benchmark::kMillisecond);

// Dense V_sky: (directions, steps, dense_stride); {48, 32, 4} is the balanced preset.
void BM_DenseVsky(benchmark::State& state) {
  const Scene& s = scene();
  VskyConfig c;
  c.directions = static_cast<int>(state.range(0));
  c.steps = static_cast<int>(state.range(1));
  c.dense_stride = static_cast<int>(state.range(2));
  for (auto _ : state) benchmark::DoNotOptimize(sky_view_factor(s.depth, s.normals, s.cam, s.pose, c));
}
BENCHMARK(BM_DenseVsky)
    ->Args({48, 32, 4})
    ->Args({24, 16, 4})
    ->Args({96, 48, 4})
    ->Args({48, 32, 1})
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

// The static cache's first update, what the first frame waits for: normals and
// the tracked dense V_sky from scratch (default knobs), with OpenCV's loops on
// range(0) threads (1: the serial computation).
void BM_CacheFirstUpdate(benchmark::State& state) {
  const Scene& s = scene();
  const int before = cv::getNumThreads();
  cv::setNumThreads(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    StaticGeometryCache cache(s.cam);
    benchmark::DoNotOptimize(cache.update(s.depth, s.pose));
  }
  cv::setNumThreads(before);
}
BENCHMARK(BM_CacheFirstUpdate)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

// A partial update of the static cache, as the pipeline makes it when a
// person stands in front of the far wall and leaves again: a 220 x 50 px
// face 1 m in front of the wall at its foot (3.6 % of the pixels, the band
// nearly every ground ray towards the wall crosses) appears and disappears in
// turn. V_sky knobs (directions, steps) as the presets; counter: the grid
// nodes with a ray marched again (of 19 481).
void BM_CachePartialUpdate(benchmark::State& state) {
  const Scene& s = scene();
  VskyConfig v;
  v.directions = static_cast<int>(state.range(0));
  v.steps = static_cast<int>(state.range(1));
  StaticGeometryCache cache(s.cam, NormalConfig{}, v);
  cache.update(s.depth, s.pose);
  cv::Mat with_person = s.depth.clone();
  with_person(cv::Rect(200, 120, 220, 50)).setTo(6.0f);
  double nodes = 0;
  bool present = false;
  for (auto _ : state) {
    present = !present;
    benchmark::DoNotOptimize(cache.update(present ? with_person : s.depth, s.pose));
    nodes += static_cast<double>(cache.last_update().nodes_marched);
  }
  state.counters["nodes_marched"] = nodes / static_cast<double>(state.iterations());
}
BENCHMARK(BM_CachePartialUpdate)
    ->Args({24, 16})
    ->Args({48, 32})
    ->Args({96, 48})
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(6);

// The same partial update over stereo-like depth: every pixel's depth off by
// a Gaussian 1 % (seeded), so the fitted normals scatter and the refit after
// a change moves them far from it, as on the public recordings. Counters per
// update: the grid nodes marched and the pixels blended or marched again.
void BM_CachePartialUpdateNoisyDepth(benchmark::State& state) {
  const Scene& s = scene();
  VskyConfig v;
  v.directions = static_cast<int>(state.range(0));
  v.steps = static_cast<int>(state.range(1));
  cv::Mat noise(s.depth.size(), CV_32F);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 0.01);
  const cv::Mat noisy = s.depth.mul(1.0f + noise);
  StaticGeometryCache cache(s.cam, NormalConfig{}, v);
  cache.update(noisy, s.pose);
  cv::Mat with_person = noisy.clone();
  with_person(cv::Rect(200, 120, 220, 50)).setTo(6.0f);
  double nodes = 0, pixels = 0;
  bool present = false;
  for (auto _ : state) {
    present = !present;
    benchmark::DoNotOptimize(cache.update(present ? with_person : noisy, s.pose));
    nodes += static_cast<double>(cache.last_update().nodes_marched);
    pixels += static_cast<double>(cache.last_update().pixels_recomputed);
  }
  state.counters["nodes_marched"] = nodes / static_cast<double>(state.iterations());
  state.counters["pixels_recomputed"] = pixels / static_cast<double>(state.iterations());
}
BENCHMARK(BM_CachePartialUpdateNoisyDepth)
    ->Args({24, 16})
    ->Args({48, 32})
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(6);

void BM_CacheHit(benchmark::State& state) {
  const Scene& s = scene();
  StaticGeometryCache cache(s.cam);
  cache.update(s.depth, s.pose);
  for (auto _ : state) benchmark::DoNotOptimize(cache.update(s.depth, s.pose));
}
BENCHMARK(BM_CacheHit)->Unit(benchmark::kMillisecond);

}  // namespace
