// Pan-tilt pose: the recording-v1 rule, calibration, and the sun in camera coordinates.
#include "probeless/pose.hpp"
#include "probeless/sun.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless {
namespace {

constexpr double kRad = M_PI / 180.0;

Pose level_north() {
  Pose p;
  p.R_world_from_camera = level_north_looking();
  p.camera_position_m = {1, 2, 3};
  return p;
}

cv::Vec3d optical_axis(const Pose& p) { return p.R_world_from_camera * cv::Vec3d(0, 0, 1); }

double max_abs_diff(const cv::Matx33d& a, const cv::Matx33d& b) {
  double m = 0;
  for (int i = 0; i < 9; ++i) m = std::max(m, std::abs(a.val[i] - b.val[i]));
  return m;
}

TEST(PoseAt, LevelNorthLookingHasTheDocumentedAxes) {
  const Pose p = level_north();
  EXPECT_LT(cv::norm(p.R_world_from_camera * cv::Vec3d(1, 0, 0) - cv::Vec3d(1, 0, 0)),
            1e-15);  // right = East
  EXPECT_LT(cv::norm(p.R_world_from_camera * cv::Vec3d(0, 1, 0) - cv::Vec3d(0, 0, -1)), 1e-15);  // down
  EXPECT_LT(cv::norm(optical_axis(p) - cv::Vec3d(0, 1, 0)), 1e-15);                              // North
  EXPECT_NEAR(cv::determinant(p.R_world_from_camera), 1.0, 1e-15);
}

TEST(PoseAt, PanPlus90TurnsANorthLookingCameraEast) {
  const Pose p = pose_at(level_north(), 90.0, std::nullopt, {});
  EXPECT_LT(cv::norm(optical_axis(p) - cv::Vec3d(1, 0, 0)), 1e-12);
  EXPECT_LT(cv::norm(p.camera_position_m - cv::Vec3d(1, 2, 3)), 1e-15);  // turns about the optical centre
}

TEST(PoseAt, PositiveTiltLooksUp) {
  const Pose p = pose_at(level_north(), std::nullopt, 30.0, {});
  const ViewDirection v = view_direction(p);
  EXPECT_NEAR(v.elevation_deg, 30, 1e-12);
  EXPECT_NEAR(v.azimuth_deg, 0, 1e-12);
  EXPECT_NEAR(v.roll_deg, 0, 1e-12);
}

TEST(PoseAt, ZeroCalibrationIsExactlyTheFormatRule) {
  Pose base;
  base.R_world_from_camera = rotation_about({0.3, -0.2, 0.9}, 37.0);
  const double pan = 23.5, tilt = -11.25;
  const double cp = std::cos(-pan * kRad), sp = std::sin(-pan * kRad);
  const double ct = std::cos(tilt * kRad), st = std::sin(tilt * kRad);
  const cv::Matx33d rz(cp, -sp, 0, sp, cp, 0, 0, 0, 1);
  const cv::Matx33d rx(1, 0, 0, 0, ct, -st, 0, st, ct);
  const Pose p = pose_at(base, pan, tilt, {});
  EXPECT_LT(max_abs_diff(p.R_world_from_camera, rz * base.R_world_from_camera * rx), 1e-14);
  EXPECT_LT(
      max_abs_diff(pose_at(base, std::nullopt, std::nullopt).R_world_from_camera, base.R_world_from_camera),
      1e-15);
}

TEST(PoseAt, OffsetsAndNorthAddToTheEncoderAngles) {
  PanTiltCalibration c;
  c.pan_offset_deg = 1.5;
  c.tilt_offset_deg = -0.75;
  const Pose a = pose_at(level_north(), 40.0, 10.0, c, 2.0);
  const Pose b = pose_at(level_north(), 43.5, 9.25, {});
  EXPECT_LT(max_abs_diff(a.R_world_from_camera, b.R_world_from_camera), 1e-12);
}

TEST(PoseAt, TiltedPanAxisTiltsTheViewWhenPanned) {
  PanTiltCalibration c;
  c.pan_axis_tilt_north_deg = 1.0;
  const Pose p = pose_at(level_north(), 90.0, 0.0, c);
  const ViewDirection v = view_direction(p);
  EXPECT_NEAR(v.azimuth_deg, 90.0, 0.05);
  EXPECT_GT(std::abs(v.elevation_deg) + std::abs(v.roll_deg), 0.9);  // the error moved somewhere
  EXPECT_LT(rotation_angle_between_deg(p.R_world_from_camera,
                                       pose_at(level_north(), 90.0, 0.0, {}).R_world_from_camera),
            1.5);
}

TEST(PoseAt, RejectsNonFiniteAngles) {
  EXPECT_THROW(pose_at(level_north(), std::nan(""), 0.0), std::invalid_argument);
  PanTiltCalibration c;
  c.tilt_axis_yaw_deg = INFINITY;
  EXPECT_THROW(pose_at(level_north(), 0.0, 0.0, c), std::invalid_argument);
}

TEST(SunInCamera, SunWhereTheCameraLooksIsOnTheOpticalAxis) {
  for (double az : {0.0, 75.0, 181.0, 300.0}) {
    for (double el : {-20.0, 0.0, 35.0, 80.0}) {
      const Pose p = pose_at(level_north(), az, el, {});
      const cv::Vec3d d = sun_in_camera(p, enu_from_azimuth_elevation(az, el));
      EXPECT_LT(cv::norm(d - cv::Vec3d(0, 0, 1)), 1e-12) << az << " " << el;
      // A sun a little further clockwise is to the right (x > 0); a higher one is up (y < 0).
      EXPECT_GT(sun_in_camera(p, enu_from_azimuth_elevation(az + 5, el))[0], 0.01);
      EXPECT_LT(sun_in_camera(p, enu_from_azimuth_elevation(az, el + 5))[1], -0.01);
    }
  }
}

TEST(ViewDirection, RollSignFollowsTheRightSide) {
  Pose p = level_north();
  // Rotate about the optical axis (camera z) so that the right side (x) lifts.
  p.R_world_from_camera = p.R_world_from_camera * rotation_about({0, 0, 1}, -10.0);
  EXPECT_NEAR(view_direction(p).roll_deg, 10.0, 1e-9);
  EXPECT_GT((p.R_world_from_camera * cv::Vec3d(1, 0, 0))[2], 0);
}

TEST(RotationAngleBetween, IsTheAngleOfTheRelativeRotation) {
  const cv::Matx33d a = rotation_about({1, 2, 3}, 20.0);
  EXPECT_NEAR(rotation_angle_between_deg(a, a * rotation_about({-1, 0, 2}, 7.5)), 7.5, 1e-9);
  EXPECT_NEAR(rotation_angle_between_deg(a, a), 0.0, 1e-9);
}

}  // namespace
}  // namespace probeless
