// The rig: camera intrinsics, camera response, disparity encoding, pose, site.
// These are the values of a recording's recording.json (recording-v1) and of a
// live camera's configuration alike.
#pragma once

#include <opencv2/core.hpp>

#include <optional>
#include <string>

namespace probeless {

// How pixel values relate to scene radiance.
struct CameraResponse {
  enum class Kind { Linear, Srgb, Gamma };
  Kind kind = Kind::Srgb;
  double gamma = 2.2;  // only for Kind::Gamma: value = radiance^(1/gamma)
};

// Pinhole intrinsics of the rectified left camera, in pixels (OpenCV's
// convention: pixel centres at integer coordinates, x right, y down).
struct CameraIntrinsics {
  std::string model;
  int width = 0;
  int height = 0;
  bool rectified = true;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double baseline_m = 0;  // distance between the two optical centres
  CameraResponse response;
};

// Camera-supplied disparity images: disparity_px = value / scale; `invalid`
// marks pixels without disparity.
struct DisparityEncoding {
  double scale = 256.0;
  int invalid = 0;
};

// The left camera in the world frame. World = local East-North-Up, metres.
// Camera = OpenCV (x right, y down, z forward). R maps camera directions to
// world directions: d_world = R_world_from_camera * d_camera.
struct Pose {
  cv::Matx33d R_world_from_camera = cv::Matx33d::eye();
  cv::Vec3d camera_position_m{0, 0, 0};
};

// WGS84 geodetic position: north and east positive, height above the ellipsoid.
struct Site {
  double latitude_deg = 0;
  double longitude_deg = 0;
  double height_m = 0;
};

struct Rig {
  CameraIntrinsics camera;
  std::optional<DisparityEncoding> disparity;  // present when frames carry disparity
  Pose pose;                                   // at pan = tilt = 0
  Site site;
};

}  // namespace probeless
