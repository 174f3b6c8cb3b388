// Pan-tilt composition and camera-frame directions (the math is in pose.hpp).
#include "probeless/pose.hpp"

#include <algorithm>
#include <opencv2/calib3d.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

namespace probeless {
namespace {

constexpr double kRadPerDeg = M_PI / 180.0;

void require_finite(double v, const char* name) {
  if (!std::isfinite(v)) throw std::invalid_argument(std::string("pose_at: ") + name + " is not finite");
}

}  // namespace

cv::Matx33d rotation_about(const cv::Vec3d& axis, double angle_deg) {
  const double n = cv::norm(axis);
  if (!(n > 0) || !std::isfinite(n) || !std::isfinite(angle_deg))
    throw std::invalid_argument("rotation_about: axis must be non-zero and finite, angle finite");
  cv::Vec3d rvec = axis * (angle_deg * kRadPerDeg / n);
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  return r;
}

cv::Matx33d level_north_looking() {
  // Columns are the camera axes in world coordinates: x -> East, y -> Down, z -> North.
  return {1, 0,  0,  //
          0, 0,  1,  //
          0, -1, 0};
}

Pose pose_at(const Pose& base, std::optional<double> pan_deg, std::optional<double> tilt_deg,
             const PanTiltCalibration& c, double north_offset_deg) {
  const double pan = pan_deg.value_or(0.0), tilt = tilt_deg.value_or(0.0);
  require_finite(pan, "pan_deg");
  require_finite(tilt, "tilt_deg");
  require_finite(north_offset_deg, "north_offset_deg");
  for (double v : {c.pan_offset_deg, c.tilt_offset_deg, c.pan_axis_tilt_east_deg, c.pan_axis_tilt_north_deg,
                   c.tilt_axis_yaw_deg, c.tilt_axis_roll_deg})
    require_finite(v, "a calibration angle");

  const cv::Vec3d pan_axis{std::tan(c.pan_axis_tilt_east_deg * kRadPerDeg),
                           std::tan(c.pan_axis_tilt_north_deg * kRadPerDeg), 1.0};
  const cv::Vec3d tilt_axis{1.0, std::tan(c.tilt_axis_roll_deg * kRadPerDeg),
                            -std::tan(c.tilt_axis_yaw_deg * kRadPerDeg)};
  Pose out = base;
  out.R_world_from_camera = rotation_about({0, 0, 1}, -north_offset_deg) *
                            rotation_about(pan_axis, -(pan + c.pan_offset_deg)) * base.R_world_from_camera *
                            rotation_about(tilt_axis, tilt + c.tilt_offset_deg);
  return out;
}

cv::Vec3d sun_in_camera(const Pose& pose, const cv::Vec3d& sun_enu) {
  return pose.R_world_from_camera.t() * sun_enu;
}

ViewDirection view_direction(const Pose& pose) {
  const cv::Matx33d& r = pose.R_world_from_camera;
  const cv::Vec3d forward{r(0, 2), r(1, 2), r(2, 2)};
  ViewDirection v;
  v.azimuth_deg = std::atan2(forward[0], forward[1]) / kRadPerDeg;
  if (v.azimuth_deg < 0) v.azimuth_deg += 360.0;
  v.elevation_deg = std::asin(std::clamp(forward[2], -1.0, 1.0)) / kRadPerDeg;
  v.roll_deg = std::atan2(r(2, 0), -r(2, 1)) / kRadPerDeg;
  return v;
}

double rotation_angle_between_deg(const cv::Matx33d& a, const cv::Matx33d& b) {
  const cv::Matx33d d = a.t() * b;
  // atan2 of sin and cos stays accurate near 0 and 180 deg, where acos does not.
  const cv::Vec3d axis_sin{d(2, 1) - d(1, 2), d(0, 2) - d(2, 0), d(1, 0) - d(0, 1)};
  return std::atan2(cv::norm(axis_sin) / 2.0, (cv::trace(d) - 1.0) / 2.0) / kRadPerDeg;
}

}  // namespace probeless
