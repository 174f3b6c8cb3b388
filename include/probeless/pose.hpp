// The pan-tilt rig: camera pose per frame from the base pose (recording-v1's
// pose at pan = tilt = 0) and the encoder angles, with mount calibration; the
// sun direction in camera coordinates.
//
// Frames: world = ENU (x East, y North, z Up); camera = OpenCV (x right,
// y down, z forward); R_world_from_camera maps camera directions to world.
//
// The rule (recording-v1): pan is a rotation about the world Up axis, positive
// turning the view from North towards East -- clockwise seen from above, i.e.
// a rotation by -pan about +z in the right-handed ENU frame. Tilt is a
// rotation about the camera's x axis after pan, positive looking up: the
// optical axis z turns towards -y (camera y points down), which is a
// right-handed rotation by +tilt about camera x. Hence
//   R(pan, tilt) = Rz(-pan) * R_base * Rx(+tilt).
// The camera rotates about its optical centre: the position is unchanged.
//
// With calibration (all angles in degrees, small):
//   pan'  = pan  + pan_offset_deg,  tilt' = tilt + tilt_offset_deg
//   a_pan  = normalise(tan(pan_axis_tilt_east), tan(pan_axis_tilt_north), 1)   (world)
//   a_tilt = normalise(1, tan(tilt_axis_roll), -tan(tilt_axis_yaw))            (camera)
//   R = Rz(-north_offset) * Rot(a_pan, -pan') * R_base * Rot(a_tilt, +tilt')
// where Rot(a, angle) is the right-handed rotation about unit axis a. The
// north offset (site.hpp, north_offset_deg) turns the whole rig about Up.
// With all-zero calibration and north offset this is exactly the format's rule.
#pragma once

#include "probeless/rig.hpp"

#include <opencv2/core.hpp>

#include <optional>
#include <vector>

namespace probeless {

struct PanTiltCalibration {
  double pan_offset_deg = 0;           // added to the pan encoder reading
  double tilt_offset_deg = 0;          // added to the tilt encoder reading
  double pan_axis_tilt_east_deg = 0;   // pan axis leaning from Up towards East
  double pan_axis_tilt_north_deg = 0;  // pan axis leaning from Up towards North
  double tilt_axis_yaw_deg = 0;        // tilt axis turned from camera x about camera y (towards -z)
  double tilt_axis_roll_deg = 0;       // tilt axis turned from camera x about camera z (towards +y)
};

// Right-handed rotation by angle_deg about a unit (or any non-zero) axis.
cv::Matx33d rotation_about(const cv::Vec3d& axis, double angle_deg);

// The level camera looking at true north: x East, y Down, z North. This is the
// pose a rig "initialised to level and North" has at pan = tilt = 0.
cv::Matx33d level_north_looking();

// The camera pose for a frame. Missing encoder angles count as 0. Non-finite
// angles or calibration throw std::invalid_argument naming the value.
Pose pose_at(const Pose& base, std::optional<double> pan_deg, std::optional<double> tilt_deg,
             const PanTiltCalibration& calibration = {}, double north_offset_deg = 0);

// A world (ENU) direction in camera coordinates: R_world_from_camera^T * d.
cv::Vec3d sun_in_camera(const Pose& pose, const cv::Vec3d& sun_enu);

// Azimuth (from north, clockwise) and elevation of the camera's optical axis,
// and its roll about the optical axis, degrees: roll = atan2(x_up, -y_up) with
// x_up, y_up the Up components of the camera x and y axes -- 0 when camera x
// is horizontal, positive when the right side of the camera tips up.
struct ViewDirection {
  double azimuth_deg = 0;
  double elevation_deg = 0;
  double roll_deg = 0;
};
ViewDirection view_direction(const Pose& pose);

// Angle between two rotations, degrees (the angle of R_a^T R_b).
double rotation_angle_between_deg(const cv::Matx33d& a, const cv::Matx33d& b);

}  // namespace probeless

// ---- Pose calibration from a checkerboard on level ground (the paper's procedure) ----
//
// The board lies level on the ground with one axis pointing north. Board frame:
// corner (c, r) of the inner-corner grid (c along a row, r down the columns) at
// ((c - (cols-1)/2) * square, (r - (rows-1)/2) * square, 0): the board centre is
// the world origin, which does not depend on which corner OpenCV lists first
// (its order may turn by 180 deg from one view to the next). The board's axes
// are horizontal and along the compass directions, so the board-to-world
// rotation is one of four turns about Up (times a flip when OpenCV's corner
// order makes the board normal point down); the one that makes the camera pose
// closest to the prior (the level-north base pose turned by the view's
// encoder angles) is taken. The prior therefore has to be right to within 45 deg.
namespace probeless {

struct CheckerboardSpec {
  int cols = 0;         // inner corners per row
  int rows = 0;         // inner corners per column
  double square_m = 0;  // side of one square, metres
};

// One image of the board: its detected corners (OpenCV order) and encoder angles.
struct BoardView {
  std::vector<cv::Point2f> corners;
  std::optional<double> pan_deg;
  std::optional<double> tilt_deg;
};

// findChessboardCorners + cornerSubPix on an 8-bit grey or RGB image; nullopt
// when the board is not found. Throws std::invalid_argument for a bad spec.
std::optional<std::vector<cv::Point2f>> detect_checkerboard(const cv::Mat& image,
                                                            const CheckerboardSpec& spec);

// Board corners in the board frame (metres, centred), in OpenCV's corner order.
std::vector<cv::Point3d> board_corners(const CheckerboardSpec& spec);

// The camera pose in the world from one view (solvePnP, iterative), the board
// orientation chosen against `prior` (R_world_from_camera), and the view's RMS
// reprojection error in pixels.
struct BoardPose {
  Pose pose;
  cv::Matx33d R_world_from_board = cv::Matx33d::eye();  // the chosen board orientation
  double rms_px = 0;
};
BoardPose camera_pose_from_board(const std::vector<cv::Point2f>& corners, const CheckerboardSpec& spec,
                                 const CameraIntrinsics& camera, const cv::Matx33d& prior);

struct PoseCalibrationResult {
  PanTiltCalibration calibration;        // relative to `base` (level north unless given)
  cv::Vec3d camera_position_m{0, 0, 0};  // optical centre (rig centre of rotation) in the board's world
  std::vector<BoardPose> views;          // per-view solvePnP poses
  double rms_px = 0;                     // reprojection RMS of the calibrated rig model over all views
  bool axes_refined = false;             // axis misalignment estimated (>= 3 views with varied pan and tilt)
};

// Fits the calibration (Ceres, Huber loss 1 px) so that pose_at(base, pan_i,
// tilt_i, calibration) reprojects every view's board. With fewer than three
// views, or without spread in both pan and tilt (> 2 deg), only the encoder
// offsets and the position are fitted. Throws std::invalid_argument for no
// views, a view without the right number of corners, or bad intrinsics.
PoseCalibrationResult calibrate_pan_tilt(const std::vector<BoardView>& views, const CheckerboardSpec& spec,
                                         const CameraIntrinsics& camera, const Pose& base);

}  // namespace probeless
