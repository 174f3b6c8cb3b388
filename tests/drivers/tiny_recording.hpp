// A small synthetic recording (a few 8x6 frames) written with RecordingWriter,
// so replay and daemon tests run in milliseconds.
#pragma once

#include "probeless/recording.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace probeless::test {

inline Rig tiny_rig() {
  Rig rig;
  rig.camera.model = "tiny";
  rig.camera.width = 8;
  rig.camera.height = 6;
  rig.camera.fx = rig.camera.fy = 10;
  rig.camera.cx = 3.5;
  rig.camera.cy = 2.5;
  rig.camera.baseline_m = 0.1;
  rig.site = {48.2, 16.4, 190};
  return rig;
}

// `frames` frames, `interval_ms` apart from 2024-04-18T08:00:00Z, indices 0..frames-1.
inline void write_tiny_recording(const std::filesystem::path& dir, int frames, int interval_ms = 250) {
  RecordingWriter writer(dir, tiny_rig());
  const TimePoint t0 = *parse_iso8601_utc("2024-04-18T08:00:00.000Z");
  for (int i = 0; i < frames; ++i) {
    Frame f;
    f.index = i;
    f.t = t0 + std::chrono::milliseconds(i * interval_ms);
    f.left = cv::Mat(6, 8, CV_8UC3, cv::Scalar(10 + i, 100, 200));
    f.right = f.left.clone();
    writer.write(f);
  }
}

// Makes every frame of a tiny recording unusable: recording.json's camera
// becomes 16 px wide while the images stay 8. False when the width was not found.
inline bool widen_camera_past_the_images(const std::filesystem::path& dir) {
  std::string json;
  {
    std::ifstream in(dir / "recording.json");
    json.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto at = json.find("\"width\": 8");
  if (at == std::string::npos) return false;
  json.replace(at, 11, "\"width\": 16");
  std::ofstream(dir / "recording.json") << json;
  return true;
}

}  // namespace probeless::test
