#include "synth/camera.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace probeless;
using namespace probeless::synth;

namespace {

double azimuth_deg(const cv::Vec3d& d) {
  double a = std::atan2(d[0], d[1]) * 180.0 / CV_PI;
  return a < 0 ? a + 360 : a;
}

}  // namespace

TEST(Camera, LookRotationIsARotationLookingWhereAsked) {
  const cv::Matx33d R = look_rotation(340.9, 27.0);
  EXPECT_NEAR(cv::determinant(R), 1.0, 1e-12);
  const cv::Matx33d I = R.t() * R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(I(i, j), i == j ? 1.0 : 0.0, 1e-12);
  const cv::Vec3d z = R * cv::Vec3d(0, 0, 1), y = R * cv::Vec3d(0, 1, 0), x = R * cv::Vec3d(1, 0, 0);
  EXPECT_NEAR(azimuth_deg(z), 340.9, 1e-9);
  EXPECT_NEAR(std::asin(-z[2]) * 180 / CV_PI, 27.0, 1e-9);
  EXPECT_NEAR(x[2], 0.0, 1e-12) << "no roll";
  EXPECT_LT(y[2], 0.0) << "camera y points down";
}

TEST(Camera, PanTurnsTowardsEastTiltLooksUp) {
  const cv::Matx33d R0 = look_rotation(0.0, 20.0);
  const cv::Vec3d z_pan = pan_tilt_rotation(R0, 10.0, 0.0) * cv::Vec3d(0, 0, 1);
  EXPECT_NEAR(azimuth_deg(z_pan), 10.0, 1e-9);
  const cv::Vec3d z_tilt = pan_tilt_rotation(R0, 0.0, 5.0) * cv::Vec3d(0, 0, 1);
  EXPECT_NEAR(std::asin(-z_tilt[2]) * 180 / CV_PI, 15.0, 1e-9);
  const cv::Matx33d R = pan_tilt_rotation(R0, 7.0, -3.0);
  EXPECT_NEAR(cv::determinant(R), 1.0, 1e-12);
}

TEST(Camera, PanTiltScheduleIsStillMovesAndStopsAgain) {
  const int n = 15;
  EXPECT_EQ(pan_tilt_at(0, n).pan_deg, 0.0);
  EXPECT_EQ(pan_tilt_at(5, n).pan_deg, 0.0);
  EXPECT_GT(pan_tilt_at(7, n).pan_deg, 0.0);
  EXPECT_LT(pan_tilt_at(7, n).pan_deg, 6.0);
  EXPECT_EQ(pan_tilt_at(10, n).pan_deg, 6.0);
  EXPECT_EQ(pan_tilt_at(14, n).tilt_deg, -3.0);
}

TEST(Camera, RigAndViews) {
  SynthConfig c;
  c.width = 161;
  c.height = 121;
  const Rig rig = make_rig(c);
  EXPECT_NEAR(rig.camera.fx, 80.5 / std::tan(33.0 * CV_PI / 180.0), 1e-9);
  EXPECT_EQ(rig.camera.cx, 80.0);
  EXPECT_EQ(rig.camera.cy, 60.0);
  EXPECT_FALSE(rig.disparity.has_value());
  const ViewCamera left = make_view(rig, rig.pose.R_world_from_camera, 0);
  const ViewCamera right = make_view(rig, rig.pose.R_world_from_camera, 1);
  EXPECT_LT(cv::norm(left.pixel_ray(80, 60).d - left.axis()), 1e-12);
  const cv::Vec3d offset = rig.pose.R_world_from_camera.t() * (right.centre - left.centre);
  EXPECT_NEAR(offset[0], c.baseline_m, 1e-12);
  EXPECT_NEAR(offset[1], 0.0, 1e-12);
  EXPECT_NEAR(offset[2], 0.0, 1e-12);
}
