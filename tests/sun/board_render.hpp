// Renders a level checkerboard (board centre at the world origin, axes East and
// North) as a camera at a known pose sees it: each square is a projected quad
// drawn at 4x resolution and area-averaged down, so edges are sub-pixel accurate.
#pragma once

#include "probeless/pose.hpp"

#include <opencv2/imgproc.hpp>

#include <array>

namespace probeless::test {

inline cv::Mat render_board(const CheckerboardSpec& spec, const CameraIntrinsics& cam, const Pose& pose) {
  constexpr int kSuper = 4;
  cv::Mat big(cam.height * kSuper, cam.width * kSuper, CV_8UC1, cv::Scalar(90));
  const double x0 = -(spec.cols + 1) / 2.0 * spec.square_m, y0 = -(spec.rows + 1) / 2.0 * spec.square_m;
  auto project = [&](double x, double y, cv::Point& out) {
    const cv::Vec3d c = pose.R_world_from_camera.t() * (cv::Vec3d(x, y, 0) - pose.camera_position_m);
    if (c[2] <= 0.01) return false;
    const double u = (cam.fx * c[0] / c[2] + cam.cx) * kSuper + (kSuper - 1) / 2.0;
    const double v = (cam.fy * c[1] / c[2] + cam.cy) * kSuper + (kSuper - 1) / 2.0;
    out = cv::Point(static_cast<int>(std::lround(u * 256)), static_cast<int>(std::lround(v * 256)));
    return true;
  };
  auto quad = [&](double xa, double ya, double xb, double yb, int grey) {
    std::array<cv::Point, 4> p;
    if (!project(xa, ya, p[0]) || !project(xb, ya, p[1]) || !project(xb, yb, p[2]) || !project(xa, yb, p[3]))
      return;
    cv::fillConvexPoly(big, p.data(), 4, cv::Scalar(grey), cv::LINE_8, 8);
  };
  const double margin = 0.7 * spec.square_m;
  const double w = (spec.cols + 1) * spec.square_m, h = (spec.rows + 1) * spec.square_m;
  quad(x0 - margin, y0 - margin, x0 + w + margin, y0 + h + margin, 235);
  for (int i = 0; i <= spec.cols; ++i)
    for (int j = 0; j <= spec.rows; ++j)
      if ((i + j) % 2 == 0)
        quad(x0 + i * spec.square_m, y0 + j * spec.square_m, x0 + (i + 1) * spec.square_m,
             y0 + (j + 1) * spec.square_m, 25);
  cv::Mat small;
  cv::resize(big, small, cv::Size(cam.width, cam.height), 0, 0, cv::INTER_AREA);
  return small;
}

}  // namespace probeless::test
