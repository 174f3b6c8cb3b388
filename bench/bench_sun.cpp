// Micro-benchmarks of the sun stage: solar position and the per-frame pose.
#include "probeless/pose.hpp"
#include "probeless/sun.hpp"

#include <benchmark/benchmark.h>

namespace {

void BM_SolarPosition(benchmark::State& state) {
  const probeless::Site site{57.0488, 9.9216, 12.0};
  probeless::TimePoint t = *probeless::parse_iso8601_utc("2021-06-21T10:00:00Z");
  for (auto _ : state) {
    benchmark::DoNotOptimize(probeless::solar_position(site, t));
    t += std::chrono::milliseconds(250);
  }
}
BENCHMARK(BM_SolarPosition);

void BM_PoseAt(benchmark::State& state) {
  probeless::Pose base;
  base.R_world_from_camera = probeless::level_north_looking();
  probeless::PanTiltCalibration c;
  c.pan_offset_deg = 0.4;
  c.pan_axis_tilt_east_deg = 0.1;
  c.tilt_axis_yaw_deg = 0.05;
  double pan = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(probeless::pose_at(base, pan, -20.0, c, 2.5));
    pan += 0.01;
  }
}
BENCHMARK(BM_PoseAt);

void BM_SunInCamera(benchmark::State& state) {
  probeless::Pose pose;
  pose.R_world_from_camera = probeless::level_north_looking();
  const cv::Vec3d sun = probeless::enu_from_azimuth_elevation(135, 40);
  for (auto _ : state) benchmark::DoNotOptimize(probeless::sun_in_camera(pose, sun));
}
BENCHMARK(BM_SunInCamera);

}  // namespace
