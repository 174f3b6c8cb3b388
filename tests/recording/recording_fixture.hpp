// A tiny valid recording written by hand, for reader tests that break it on purpose.
#pragma once

#include "test_support.hpp"

#include "probeless/image_file.hpp"

#include <fstream>
#include <string>

namespace probeless::test {

inline const char* kRigJson = R"({
  "format": "illum-recording", "version": 1,
  "camera": {"model": "test", "width": 8, "height": 6, "rectified": true,
             "fx": 10.0, "fy": 10.0, "cx": 3.5, "cy": 2.5, "baseline_m": 0.1, "response": "srgb"},
  "disparity": {"scale": 256.0, "invalid": 0},
  "pose": {"R_world_from_camera": [1,0,0, 0,0,1, 0,-1,0], "camera_position_m": [0, 0, 2]},
  "site": {"latitude_deg": 57.0, "longitude_deg": 9.9, "height_m": 10.0},
  "future_key": {"ignored": true}
})";

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::trunc) << text;
}

// Writes recording.json, two frames of 8x6 images and frames.jsonl.
inline void write_small_recording(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir / "left");
  std::filesystem::create_directories(dir / "right");
  std::filesystem::create_directories(dir / "disparity");
  write_text(dir / "recording.json", kRigJson);
  for (int i = 0; i < 2; ++i) {
    cv::Mat img(6, 8, CV_8UC3, cv::Scalar(10 * i, 100, 200));  // BGR on disk
    const std::string n = "00000" + std::to_string(i) + ".png";
    probeless::write_png(dir / "left" / n, img);
    probeless::write_png(dir / "right" / n, img);
    cv::Mat d(6, 8, CV_16UC1, cv::Scalar(256 * 4));
    d.at<uint16_t>(0, 0) = 0;
    probeless::write_png(dir / "disparity" / n, d);
  }
  write_text(dir / "frames.jsonl",
             "{\"index\": 0, \"t\": \"2009-05-12T11:30:00.000Z\", \"left\": \"left/000000.png\", \"right\": "
             "\"right/000000.png\", \"disparity\": \"disparity/000000.png\"}\n"
             "{\"index\": 1, \"t\": \"2009-05-12T11:30:00.250Z\", \"left\": \"left/000001.png\", \"right\": "
             "\"right/000001.png\", \"pan_deg\": 12.5, \"tilt_deg\": -3.0, \"extra\": 1}\n");
}

}  // namespace probeless::test
