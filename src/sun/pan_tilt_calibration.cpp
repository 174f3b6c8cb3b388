// Pan-tilt calibration: encoder offsets and axis misalignment from several
// board views, by bundle adjustment of the rig model of pose.hpp (Ceres).
#include "probeless/pose.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace probeless {
namespace {

// Parameter block "calibration": the six PanTiltCalibration angles in degrees,
// in declaration order. Block "position": the optical centre in the world.
enum CalibrationIndex { kPanOffset, kTiltOffset, kPanAxisEast, kPanAxisNorth, kTiltAxisYaw, kTiltAxisRoll };

// Reprojection of one board corner through pose_at's model, written for
// autodiff: d_cam = Rot(a_tilt, -tilt') R_base^T Rot(a_pan, +pan') (X - C).
struct CornerResidual {
  cv::Vec3d world;
  cv::Point2d observed;
  double pan_deg, tilt_deg;
  cv::Matx33d r_base;
  double fx, fy, cx, cy;

  template <typename T>
  bool operator()(const T* calib, const T* position, T* residual) const {
    using std::sqrt;
    using std::tan;
    const T d2r = T(std::numbers::pi / 180.0);
    T pan_axis[3] = {tan(calib[kPanAxisEast] * d2r), tan(calib[kPanAxisNorth] * d2r), T(1)};
    const T pan_norm = sqrt(pan_axis[0] * pan_axis[0] + pan_axis[1] * pan_axis[1] + T(1));
    const T pan_angle = (T(pan_deg) + calib[kPanOffset]) * d2r;
    for (T& a : pan_axis) a *= pan_angle / pan_norm;

    T tilt_axis[3] = {T(1), tan(calib[kTiltAxisRoll] * d2r), -tan(calib[kTiltAxisYaw] * d2r)};
    const T tilt_norm = sqrt(T(1) + tilt_axis[1] * tilt_axis[1] + tilt_axis[2] * tilt_axis[2]);
    const T tilt_angle = -(T(tilt_deg) + calib[kTiltOffset]) * d2r;
    for (T& a : tilt_axis) a *= tilt_angle / tilt_norm;

    const T v[3] = {T(world[0]) - position[0], T(world[1]) - position[1], T(world[2]) - position[2]};
    T v1[3];
    ceres::AngleAxisRotatePoint(pan_axis, v, v1);
    T v2[3];
    for (int i = 0; i < 3; ++i)
      v2[i] = T(r_base(0, i)) * v1[0] + T(r_base(1, i)) * v1[1] + T(r_base(2, i)) * v1[2];
    T c[3];
    ceres::AngleAxisRotatePoint(tilt_axis, v2, c);
    if (c[2] <= T(1e-9)) return false;  // behind the camera
    residual[0] = T(fx) * c[0] / c[2] + T(cx) - T(observed.x);
    residual[1] = T(fy) * c[1] / c[2] + T(cy) - T(observed.y);
    return true;
  }
};

bool has_spread(const std::vector<BoardView>& views, bool pan) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& v : views) {
    const double a = (pan ? v.pan_deg : v.tilt_deg).value_or(0.0);
    lo = std::min(lo, a);
    hi = std::max(hi, a);
  }
  return hi - lo > 2.0;
}

}  // namespace

PoseCalibrationResult calibrate_pan_tilt(const std::vector<BoardView>& views, const CheckerboardSpec& spec,
                                         const CameraIntrinsics& camera, const Pose& base) {
  if (views.empty()) throw std::invalid_argument("calibrate_pan_tilt: no board views");
  const std::vector<cv::Point3d> object = board_corners(spec);
  PoseCalibrationResult result;

  // Per-view poses; the encoder angles give the prior that fixes the board orientation.
  cv::Vec3d mean_position{0, 0, 0};
  for (std::size_t i = 0; i < views.size(); ++i) {
    const BoardView& v = views[i];
    for (double a : {v.pan_deg.value_or(0.0), v.tilt_deg.value_or(0.0)})
      if (!std::isfinite(a))
        throw std::invalid_argument("calibrate_pan_tilt: view " + std::to_string(i + 1) +
                                    " has a non-finite angle");
    const Pose prior = pose_at(base, v.pan_deg, v.tilt_deg);
    result.views.push_back(camera_pose_from_board(v.corners, spec, camera, prior.R_world_from_camera));
    mean_position += result.views.back().pose.camera_position_m;
  }
  mean_position /= static_cast<double>(views.size());

  // Start the offsets from the first view: the pan/tilt that best turn the
  // base's optical axis into the observed one.
  double calib[6] = {0, 0, 0, 0, 0, 0};
  {
    const ViewDirection seen = view_direction(result.views[0].pose);
    const ViewDirection zero = view_direction(pose_at(base, views[0].pan_deg, views[0].tilt_deg));
    calib[kPanOffset] = std::remainder(seen.azimuth_deg - zero.azimuth_deg, 360.0);
    calib[kTiltOffset] = seen.elevation_deg - zero.elevation_deg;
  }
  double position[3] = {mean_position[0], mean_position[1], mean_position[2]};

  ceres::Problem problem;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const BoardView& v = views[i];
    for (std::size_t j = 0; j < object.size(); ++j) {
      const cv::Vec3d world =
          result.views[i].R_world_from_board * cv::Vec3d(object[j].x, object[j].y, object[j].z);
      auto* cost = new ceres::AutoDiffCostFunction<CornerResidual, 2, 6, 3>(new CornerResidual{
          world, cv::Point2d(v.corners[j]), v.pan_deg.value_or(0.0), v.tilt_deg.value_or(0.0),
          base.R_world_from_camera, camera.fx, camera.fy, camera.cx, camera.cy});
      problem.AddResidualBlock(cost, new ceres::HuberLoss(1.0), calib, position);
    }
  }
  result.axes_refined = views.size() >= 3 && has_spread(views, true) && has_spread(views, false);
  if (!result.axes_refined)
    problem.SetManifold(
        calib, new ceres::SubsetManifold(6, {kPanAxisEast, kPanAxisNorth, kTiltAxisYaw, kTiltAxisRoll}));

  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  if (!summary.IsSolutionUsable())
    throw std::invalid_argument("calibrate_pan_tilt: the fit failed: " + summary.BriefReport());

  result.calibration = {calib[0], calib[1], calib[2], calib[3], calib[4], calib[5]};
  result.calibration.pan_offset_deg = std::remainder(result.calibration.pan_offset_deg, 360.0);
  result.camera_position_m = {position[0], position[1], position[2]};

  // RMS of the plain (un-robustified) residuals.
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const Pose p = pose_at(Pose{base.R_world_from_camera, result.camera_position_m}, views[i].pan_deg,
                           views[i].tilt_deg, result.calibration);
    for (std::size_t j = 0; j < object.size(); ++j) {
      const cv::Vec3d world =
          result.views[i].R_world_from_board * cv::Vec3d(object[j].x, object[j].y, object[j].z);
      const cv::Vec3d c = p.R_world_from_camera.t() * (world - p.camera_position_m);
      const double du = camera.fx * c[0] / c[2] + camera.cx - views[i].corners[j].x;
      const double dv = camera.fy * c[1] / c[2] + camera.cy - views[i].corners[j].y;
      sum += du * du + dv * dv;
      ++n;
    }
  }
  result.rms_px = std::sqrt(sum / static_cast<double>(n));
  return result;
}

}  // namespace probeless
