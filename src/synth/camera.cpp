#include "synth/camera.hpp"

#include <cmath>

namespace probeless::synth {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

}  // namespace

double focal_length_px(const SynthConfig& config) {
  if (config.fx > 0) return config.fx;
  return 0.5 * config.width / std::tan(0.5 * 66.0 * kDeg);
}

cv::Matx33d look_rotation(double view_azimuth_deg, double pitch_down_deg) {
  const double az = view_azimuth_deg * kDeg, p = pitch_down_deg * kDeg;
  const cv::Vec3d z{std::sin(az) * std::cos(p), std::cos(az) * std::cos(p), -std::sin(p)};
  const cv::Vec3d x{std::cos(az), -std::sin(az), 0};
  const cv::Vec3d y = z.cross(x);
  return {x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]};
}

cv::Matx33d pan_tilt_rotation(const cv::Matx33d& R0, double pan_deg, double tilt_deg) {
  const double p = -pan_deg * kDeg, t = tilt_deg * kDeg;
  const cv::Matx33d Rz(std::cos(p), -std::sin(p), 0, std::sin(p), std::cos(p), 0, 0, 0, 1);
  const cv::Matx33d Rx(1, 0, 0, 0, std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t));
  return Rz * R0 * Rx;
}

PanTilt pan_tilt_at(int frame, int frame_count) {
  const double a = frame_count / 3.0, b = 2.0 * frame_count / 3.0;
  double u = b > a ? (frame - a) / (b - a) : 0.0;
  u = std::clamp(u, 0.0, 1.0);
  const double s = u * u * (3 - 2 * u);
  return {6.0 * s, -3.0 * s};
}

Rig make_rig(const SynthConfig& config) {
  Rig rig;
  const double fx = focal_length_px(config);
  rig.camera = {"probeless synth (pinhole stereo pair)",
                config.width,
                config.height,
                true,
                fx,
                fx,
                0.5 * (config.width - 1),
                0.5 * (config.height - 1),
                config.baseline_m,
                {CameraResponse::Kind::Srgb, 2.2}};
  if (config.with_disparity) rig.disparity = DisparityEncoding{256.0, 0};
  rig.pose.R_world_from_camera = look_rotation(config.view_azimuth_deg, config.pitch_down_deg);
  rig.pose.camera_position_m = {0, 0, config.camera_height_m};
  rig.site = config.site;
  return rig;
}

Ray ViewCamera::pixel_ray(int x, int y) const {
  const cv::Vec3d dc{(x - cx) / fx, (y - cy) / fy, 1.0};
  const cv::Vec3d dw = R_world_from_camera * dc;
  return {centre, dw * (1.0 / cv::norm(dw))};
}

cv::Vec3d ViewCamera::axis() const { return R_world_from_camera * cv::Vec3d(0, 0, 1); }

ViewCamera make_view(const Rig& rig, const cv::Matx33d& R_world_from_camera, int view) {
  ViewCamera v;
  v.fx = rig.camera.fx;
  v.fy = rig.camera.fy;
  v.cx = rig.camera.cx;
  v.cy = rig.camera.cy;
  v.width = rig.camera.width;
  v.height = rig.camera.height;
  v.R_world_from_camera = R_world_from_camera;
  v.centre = rig.pose.camera_position_m +
             R_world_from_camera * cv::Vec3d(view == 1 ? rig.camera.baseline_m : 0, 0, 0);
  return v;
}

}  // namespace probeless::synth
