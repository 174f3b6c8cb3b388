// Frame checks and the exposure and ground measurements of a linearised frame.
#include "pipeline/frame_measures.hpp"

#include "probeless/select.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace probeless {

std::string check_frame(const Frame& f, const Rig& rig) {
  const cv::Size expected(rig.camera.width, rig.camera.height);
  if (f.left.empty() || f.right.empty())
    return "frame " + std::to_string(f.index) + ": missing left or right image";
  if (f.left.size() != expected || f.right.size() != expected)
    return "frame " + std::to_string(f.index) + ": image size differs from the rig's " +
           std::to_string(expected.width) + "x" + std::to_string(expected.height);
  if (f.left.type() != f.right.type() || f.left.channels() != 3 ||
      (f.left.depth() != CV_8U && f.left.depth() != CV_16U && f.left.depth() != CV_32F))
    return "frame " + std::to_string(f.index) + ": expected two RGB images of one 8-, 16-bit or float type";
  if (!f.disparity.empty() && (f.disparity.size() != expected || f.disparity.type() != CV_32FC1))
    return "frame " + std::to_string(f.index) + ": disparity must be CV_32F of the image size";
  if ((f.pan_deg && !std::isfinite(*f.pan_deg)) || (f.tilt_deg && !std::isfinite(*f.tilt_deg)))
    return "frame " + std::to_string(f.index) + ": pan/tilt angle is not finite";
  return "";
}

// On every 4th pixel of every 4th row: the luminance and each channel go
// straight into a vector of their own, sized for the whole sample once. The
// medians are histogram selections (select.hpp): four nth_elements over
// ~19 k values each were most of the stage.
ExposureInput exposure_of(const LinearImage& img) {
  const int step = 4;
  const std::size_t most = static_cast<std::size_t>((img.rgb.rows + step - 1) / step) *
                           static_cast<std::size_t>((img.rgb.cols + step - 1) / step);
  std::vector<float> lum, r, g, b;
  for (std::vector<float>* v : {&lum, &r, &g, &b}) v->reserve(most);
  for (int y = 0; y < img.rgb.rows; y += step) {
    const auto* p = img.rgb.ptr<cv::Vec3f>(y);
    const auto* f = img.flags.ptr<std::uint8_t>(y);
    for (int x = 0; x < img.rgb.cols; x += step) {
      if (f[x] != 0) continue;
      lum.push_back(0.2126f * p[x][0] + 0.7152f * p[x][1] + 0.0722f * p[x][2]);
      r.push_back(p[x][0]);
      g.push_back(p[x][1]);
      b.push_back(p[x][2]);
    }
  }
  ExposureInput e;
  if (lum.empty()) return e;
  e.level = median_inplace(lum);
  e.frame_median = cv::Vec3d(median_inplace(r), median_inplace(g), median_inplace(b));
  return e;
}

cv::Vec3d ground_mean_of(const LinearImage& img, const cv::Mat& normals_world) {
  const double min_up = std::cos(30.0 * CV_PI / 180.0);
  cv::Vec3d sum(0, 0, 0);
  long n = 0;
  const int step = 4;
  for (int y = 0; y < img.rgb.rows && y < normals_world.rows; y += step) {
    const auto* p = img.rgb.ptr<cv::Vec3f>(y);
    const auto* f = img.flags.ptr<std::uint8_t>(y);
    const auto* nw = normals_world.ptr<cv::Vec3f>(y);
    for (int x = 0; x < img.rgb.cols && x < normals_world.cols; x += step) {
      if (f[x] != 0 || !(nw[x][2] >= min_up)) continue;  // NaN normals fail the test
      sum += cv::Vec3d(p[x][0], p[x][1], p[x][2]);
      ++n;
    }
  }
  if (n == 0) return {NAN, NAN, NAN};
  return sum / static_cast<double>(n);
}

}  // namespace probeless
