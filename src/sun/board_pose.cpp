// Camera pose from one image of a level, north-aligned checkerboard.
#include "probeless/pose.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace probeless {
namespace {

void check_spec(const CheckerboardSpec& spec) {
  if (spec.cols < 2 || spec.rows < 2 || spec.cols > 1000 || spec.rows > 1000)
    throw std::invalid_argument("checkerboard: need at least 2x2 inner corners, got " +
                                std::to_string(spec.cols) + "x" + std::to_string(spec.rows));
  if (!std::isfinite(spec.square_m) || spec.square_m <= 0)
    throw std::invalid_argument("checkerboard: square size " + std::to_string(spec.square_m) +
                                " m is not a positive length");
}

cv::Matx33d camera_matrix(const CameraIntrinsics& c) {
  if (!(c.fx > 0) || !(c.fy > 0) || !std::isfinite(c.cx) || !std::isfinite(c.cy) || !std::isfinite(c.fx) ||
      !std::isfinite(c.fy))
    throw std::invalid_argument("camera intrinsics: fx, fy must be positive and cx, cy finite");
  return {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1};
}

}  // namespace

std::vector<cv::Point3d> board_corners(const CheckerboardSpec& spec) {
  check_spec(spec);
  std::vector<cv::Point3d> pts;
  pts.reserve(static_cast<std::size_t>(spec.cols * spec.rows));
  for (int r = 0; r < spec.rows; ++r)
    for (int c = 0; c < spec.cols; ++c)
      pts.emplace_back((c - (spec.cols - 1) / 2.0) * spec.square_m,
                       (r - (spec.rows - 1) / 2.0) * spec.square_m, 0.0);
  return pts;
}

std::optional<std::vector<cv::Point2f>> detect_checkerboard(const cv::Mat& image,
                                                            const CheckerboardSpec& spec) {
  check_spec(spec);
  if (image.empty()) throw std::invalid_argument("checkerboard: empty image");
  cv::Mat grey;
  if (image.channels() == 3)
    cv::cvtColor(image, grey, cv::COLOR_RGB2GRAY);
  else if (image.channels() == 1)
    grey = image;
  else
    throw std::invalid_argument("checkerboard: image must have 1 or 3 channels");
  if (grey.depth() != CV_8U) grey.convertTo(grey, CV_8U, grey.depth() == CV_16U ? 1.0 / 257.0 : 255.0);
  std::vector<cv::Point2f> corners;
  const cv::Size pattern(spec.cols, spec.rows);
  if (!cv::findChessboardCorners(grey, pattern, corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return std::nullopt;
  cv::cornerSubPix(grey, corners, cv::Size(7, 7), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 100, 1e-4));
  return corners;
}

BoardPose camera_pose_from_board(const std::vector<cv::Point2f>& corners, const CheckerboardSpec& spec,
                                 const CameraIntrinsics& camera, const cv::Matx33d& prior) {
  const std::vector<cv::Point3d> object = board_corners(spec);
  if (corners.size() != object.size())
    throw std::invalid_argument("checkerboard: " + std::to_string(corners.size()) + " corners for a " +
                                std::to_string(spec.cols) + "x" + std::to_string(spec.rows) + " board");
  const cv::Matx33d k = camera_matrix(camera);
  std::vector<cv::Point2d> image(corners.begin(), corners.end());
  cv::Vec3d rvec, tvec;
  if (!cv::solvePnP(object, image, k, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_ITERATIVE))
    throw std::invalid_argument("checkerboard: solvePnP found no pose");
  cv::Matx33d r_cam_from_board;
  cv::Rodrigues(rvec, r_cam_from_board);
  const cv::Matx33d r_board_from_cam = r_cam_from_board.t();
  const cv::Vec3d centre_board = -(r_board_from_cam * tvec);

  // The board normal (board z) points up when the camera sees it from z > 0.
  const double up = centre_board[2] >= 0 ? 1.0 : -1.0;
  BoardPose best;
  double best_angle = std::numeric_limits<double>::infinity();
  for (int quarter = 0; quarter < 4; ++quarter) {
    const double a = quarter * M_PI / 2;
    // Board x -> horizontal direction at angle a; board z -> +-Up; y = z x x.
    const cv::Vec3d bx{std::cos(a), std::sin(a), 0}, bz{0, 0, up};
    const cv::Vec3d by = bz.cross(bx);
    const cv::Matx33d r_world_from_board(bx[0], by[0], bz[0], bx[1], by[1], bz[1], bx[2], by[2], bz[2]);
    const cv::Matx33d r = r_world_from_board * r_board_from_cam;
    const double angle = rotation_angle_between_deg(r, prior);
    if (angle < best_angle) {
      best_angle = angle;
      best.pose.R_world_from_camera = r;
      best.pose.camera_position_m = r_world_from_board * centre_board;
      best.R_world_from_board = r_world_from_board;
    }
  }
  std::vector<cv::Point2d> projected;
  cv::projectPoints(object, rvec, tvec, k, cv::noArray(), projected);
  double sum = 0;
  for (std::size_t i = 0; i < image.size(); ++i) {
    const cv::Point2d d = projected[i] - image[i];
    sum += d.dot(d);
  }
  best.rms_px = std::sqrt(sum / static_cast<double>(image.size()));
  return best;
}

}  // namespace probeless
