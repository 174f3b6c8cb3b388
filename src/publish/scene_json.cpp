#include "scene_json.hpp"

#include "probeless/image_file.hpp"
#include "probeless/response.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace probeless::publish {
namespace {

using nlohmann::json;

cv::Vec3d in_frame(const cv::Vec3d& enu, VectorFrame frame) {
  return frame == VectorFrame::Yup ? enu_to_yup(enu) : enu;
}

// Flat [x, y, z, ...]; vertices without a surface are sent as 0 (no triangle uses them).
json flat(const std::vector<cv::Vec3f>& v, VectorFrame frame) {
  json out = json::array();
  for (const cv::Vec3f& p : v) {
    const bool ok = std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
    const cv::Vec3d q = ok ? in_frame(cv::Vec3d(p[0], p[1], p[2]), frame) : cv::Vec3d(0, 0, 0);
    for (int c = 0; c < 3; ++c) out.push_back(std::round(q[c] * 1e4) / 1e4);
  }
  return out;
}

const char* response_kind(CameraResponse::Kind k) {
  switch (k) {
    case CameraResponse::Kind::Linear:
      return "linear";
    case CameraResponse::Kind::Srgb:
      return "srgb";
    case CameraResponse::Kind::Gamma:
      return "gamma";
  }
  return "srgb";
}

}  // namespace

json scene_json(const SceneModel& m, const SceneSnapshot& s, const Illumination& light, VectorFrame frame) {
  if (frame == VectorFrame::Camera) frame = VectorFrame::Enu;  // a mesh in the camera frame is not offered
  json uv = json::array();
  for (const cv::Vec2f& t : m.uv) {
    uv.push_back(std::round(t[0] * 1e6) / 1e6);
    uv.push_back(std::round(t[1] * 1e6) / 1e6);
  }
  // R_world_from_camera in `frame`: its columns are the camera's x (right),
  // y (down) and z (forward) axes in that frame.
  const cv::Matx33d to_frame =
      frame == VectorFrame::Yup ? cv::Matx33d(1, 0, 0, 0, 0, 1, 0, -1, 0) : cv::Matx33d::eye();
  const cv::Matx33d Rf = to_frame * s.pose.R_world_from_camera;
  json R = json::array();
  for (int r = 0; r < 3; ++r) R.push_back(json::array({Rf(r, 0), Rf(r, 1), Rf(r, 2)}));
  const cv::Vec3d pos = in_frame(s.pose.camera_position_m, frame);
  json change = json::array();
  for (double c : m.albedo_change) change.push_back(c);
  return json{
      {"class", "SCENE"},
      {"frame_index", m.frame_index},
      {"frame", to_string(frame)},
      {"image", {{"width", s.depth.cols}, {"height", s.depth.rows}}},
      {"camera", {{"fx", s.camera.fx}, {"fy", s.camera.fy}, {"cx", s.camera.cx}, {"cy", s.camera.cy}}},
      {"R_world_from_camera", std::move(R)},
      {"camera_position", json::array({pos[0], pos[1], pos[2]})},
      {"response", {{"kind", response_kind(s.camera.response.kind)}, {"gamma", s.camera.response.gamma}}},
      {"grid", {{"width", m.grid_width}, {"height", m.grid_height}, {"step_px", m.step_px}}},
      {"positions", flat(m.positions_enu, frame)},
      {"normals", flat(m.normals_enu, frame)},
      {"uv", std::move(uv)},
      {"indices", m.indices},
      {"albedo", "/albedo.png?frame_index=" + std::to_string(m.frame_index)},
      {"albedo_scale", albedo_scale(m)},
      {"albedo_change", std::move(change)},
      {"light",
       {{"frame_index", light.frame_index},
        {"model", to_string(light.model)},
        {"sky_irradiance",
         json::array({light.sky_irradiance[0], light.sky_irradiance[1], light.sky_irradiance[2]})},
        {"sun_irradiance",
         json::array({light.sun_irradiance[0], light.sun_irradiance[1], light.sun_irradiance[2]})}}}};
}

double albedo_scale(const SceneModel& m) {
  double top = 1;
  const cv::Mat& a = m.albedo_image;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x)
      for (int c = 0; c < 3; ++c) {
        const float v = a.at<cv::Vec3f>(y, x)[c];
        if (std::isfinite(v)) top = std::max(top, static_cast<double>(v));
      }
  return top;
}

std::string albedo_png(const SceneModel& m) {
  const double scale = albedo_scale(m);
  const cv::Mat& a = m.albedo_image;
  cv::Mat bgra(a.size(), CV_8UC4, cv::Scalar(0, 0, 0, 0));
  CameraResponse srgb;
  srgb.kind = CameraResponse::Kind::Srgb;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      const cv::Vec3f v = a.at<cv::Vec3f>(y, x);
      if (!(std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]))) continue;
      auto enc = [&](float u) {
        return cv::saturate_cast<uchar>(std::lround(255.0 * encode_value(u / scale, srgb)));
      };
      bgra.at<cv::Vec4b>(y, x) = cv::Vec4b(enc(v[2]), enc(v[1]), enc(v[0]), 255);
    }
  const std::vector<std::uint8_t> buf = encode_png(bgra, "albedo map");
  return std::string(buf.begin(), buf.end());
}

std::string frame_jpeg(const SceneSnapshot& s, int quality) {
  cv::Mat img = s.left_encoded;
  if (img.depth() == CV_16U) img.convertTo(img, CV_8U, 1.0 / 257.0);
  if (img.depth() == CV_32F) img.convertTo(img, CV_8U, 255.0);
  cv::Mat bgr;
  cv::cvtColor(img, bgr, img.channels() == 1 ? cv::COLOR_GRAY2BGR : cv::COLOR_RGB2BGR);
  const std::vector<std::uint8_t> buf = encode_jpeg(bgr, quality, "frame");
  return std::string(buf.begin(), buf.end());
}

}  // namespace probeless::publish
