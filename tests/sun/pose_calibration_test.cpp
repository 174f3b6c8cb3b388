// Pose calibration on synthetic views of a level, north-aligned board rendered
// from a rig with known encoder offsets and axis misalignment.
#include "board_render.hpp"
#include "probeless/pose.hpp"

#include <gtest/gtest.h>

namespace probeless {
namespace {

CameraIntrinsics test_camera() {
  CameraIntrinsics c;
  c.width = 800;
  c.height = 600;
  c.fx = c.fy = 420;
  c.cx = 399.5;
  c.cy = 299.5;
  return c;
}

const CheckerboardSpec kBoard{9, 6, 0.12};

Pose rig_base() {
  Pose p;
  p.R_world_from_camera = level_north_looking();
  p.camera_position_m = {0.05, -1.2, 1.4};  // 1.2 m south of the board centre, 1.4 m above it
  return p;
}

PanTiltCalibration truth_calibration() {
  PanTiltCalibration c;
  c.pan_offset_deg = 1.2;
  c.tilt_offset_deg = -0.8;
  c.pan_axis_tilt_east_deg = 0.4;
  c.pan_axis_tilt_north_deg = -0.3;
  c.tilt_axis_yaw_deg = 0.3;
  c.tilt_axis_roll_deg = -0.2;
  return c;
}

struct Encoder {
  double pan, tilt;
};
const std::vector<Encoder> kEncoders{{-20, -42}, {-10, -52}, {0, -60}, {10, -45},
                                     {20, -55},  {5, -38},   {-5, -48}};

std::vector<BoardView> render_views(const PanTiltCalibration& truth) {
  std::vector<BoardView> views;
  for (const Encoder& e : kEncoders) {
    const Pose p = pose_at(rig_base(), e.pan, e.tilt, truth);
    const cv::Mat image = test::render_board(kBoard, test_camera(), p);
    const auto corners = detect_checkerboard(image, kBoard);
    EXPECT_TRUE(corners.has_value()) << "board not found at pan " << e.pan << " tilt " << e.tilt;
    if (corners) views.push_back({*corners, e.pan, e.tilt});
  }
  return views;
}

TEST(BoardPose, RecoversTheCameraPoseOfOneView) {
  const Pose truth = pose_at(rig_base(), 12.0, -50.0, truth_calibration());
  const cv::Mat image = test::render_board(kBoard, test_camera(), truth);
  const auto corners = detect_checkerboard(image, kBoard);
  ASSERT_TRUE(corners.has_value());
  const BoardPose seen = camera_pose_from_board(*corners, kBoard, test_camera(),
                                                pose_at(rig_base(), 12.0, -50.0).R_world_from_camera);
  EXPECT_LT(rotation_angle_between_deg(seen.pose.R_world_from_camera, truth.R_world_from_camera), 0.1);
  EXPECT_LT(cv::norm(seen.pose.camera_position_m - truth.camera_position_m), 0.01);
  EXPECT_LT(seen.rms_px, 0.3);
}

TEST(BoardPose, OrientationFollowsThePriorNotTheCornerOrder) {
  // Looking at the board from the north (pan 180): the corner order flips, the pose must not.
  Pose base = rig_base();
  base.camera_position_m = {0, 1.2, 1.4};
  const Pose truth = pose_at(base, 180.0, -50.0);
  const auto corners = detect_checkerboard(test::render_board(kBoard, test_camera(), truth), kBoard);
  ASSERT_TRUE(corners.has_value());
  const BoardPose seen = camera_pose_from_board(*corners, kBoard, test_camera(),
                                                pose_at(base, 175.0, -45.0).R_world_from_camera);
  EXPECT_LT(rotation_angle_between_deg(seen.pose.R_world_from_camera, truth.R_world_from_camera), 0.1);
  EXPECT_LT(cv::norm(seen.pose.camera_position_m - truth.camera_position_m), 0.01);
}

TEST(PanTiltCalibration, RecoversOffsetsAndAxisMisalignment) {
  const PanTiltCalibration truth = truth_calibration();
  const auto views = render_views(truth);
  ASSERT_EQ(views.size(), kEncoders.size());
  Pose base = rig_base();
  base.camera_position_m = {0, 0, 0};  // unknown: fitted
  const PoseCalibrationResult r = calibrate_pan_tilt(views, kBoard, test_camera(), base);
  EXPECT_TRUE(r.axes_refined);
  EXPECT_NEAR(r.calibration.pan_offset_deg, truth.pan_offset_deg, 0.05);
  EXPECT_NEAR(r.calibration.tilt_offset_deg, truth.tilt_offset_deg, 0.05);
  EXPECT_NEAR(r.calibration.pan_axis_tilt_east_deg, truth.pan_axis_tilt_east_deg, 0.1);
  EXPECT_NEAR(r.calibration.pan_axis_tilt_north_deg, truth.pan_axis_tilt_north_deg, 0.1);
  EXPECT_NEAR(r.calibration.tilt_axis_yaw_deg, truth.tilt_axis_yaw_deg, 0.1);
  EXPECT_NEAR(r.calibration.tilt_axis_roll_deg, truth.tilt_axis_roll_deg, 0.1);
  EXPECT_LT(cv::norm(r.camera_position_m - rig_base().camera_position_m), 0.01);
  EXPECT_LT(r.rms_px, 0.3);
  std::cout << "calibration error: pan " << r.calibration.pan_offset_deg - truth.pan_offset_deg << " tilt "
            << r.calibration.tilt_offset_deg - truth.tilt_offset_deg << " deg, rms " << r.rms_px << " px\n";
}

TEST(PanTiltCalibration, FewViewsFitOnlyTheOffsets) {
  PanTiltCalibration truth;
  truth.pan_offset_deg = -2.0;
  truth.tilt_offset_deg = 0.5;
  auto views = render_views(truth);
  views.resize(2);
  Pose base = rig_base();
  const PoseCalibrationResult r = calibrate_pan_tilt(views, kBoard, test_camera(), base);
  EXPECT_FALSE(r.axes_refined);
  EXPECT_EQ(r.calibration.tilt_axis_yaw_deg, 0.0);
  EXPECT_NEAR(r.calibration.pan_offset_deg, -2.0, 0.05);
  EXPECT_NEAR(r.calibration.tilt_offset_deg, 0.5, 0.05);
}

TEST(PanTiltCalibration, RejectsBadInput) {
  EXPECT_THROW(calibrate_pan_tilt({}, kBoard, test_camera(), rig_base()), std::invalid_argument);
  BoardView short_view;
  short_view.corners.resize(5);
  EXPECT_THROW(calibrate_pan_tilt({short_view}, kBoard, test_camera(), rig_base()), std::invalid_argument);
  EXPECT_THROW(detect_checkerboard(cv::Mat(), kBoard), std::invalid_argument);
  EXPECT_THROW(detect_checkerboard(cv::Mat(10, 10, CV_8UC1), {1, 6, 0.1}), std::invalid_argument);
  EXPECT_THROW(board_corners({9, 6, -0.1}), std::invalid_argument);
  EXPECT_FALSE(detect_checkerboard(cv::Mat(600, 800, CV_8UC1, cv::Scalar(128)), kBoard).has_value());
}

}  // namespace
}  // namespace probeless
