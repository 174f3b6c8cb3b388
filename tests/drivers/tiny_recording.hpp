// A small synthetic recording (a few 8x6 frames) written with RecordingWriter,
// so replay and daemon tests run in milliseconds.
#pragma once

#include "probeless/recording.hpp"

#include <filesystem>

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

}  // namespace probeless::test
