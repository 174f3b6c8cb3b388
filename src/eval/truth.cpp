// truth-v1 reader.
#include "probeless/truth.hpp"

#include "probeless/error.hpp"
#include "probeless/image_file.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>

namespace probeless {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string frame_png(std::size_t i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06zu.png", i);
  return buf;
}

Rgb rgb_of(const json& doc, const char* key, const std::string& file) {
  if (!doc.contains(key) || !doc[key].is_array() || doc[key].size() != 3)
    throw InputError(file, 0, std::string(key) + ": expected an array of 3 numbers");
  Rgb out{};
  for (std::size_t c = 0; c < 3; ++c) {
    if (!doc[key][c].is_number()) throw InputError(file, 0, std::string(key) + ": expected numbers");
    out[c] = doc[key][c].get<double>();
  }
  return out;
}

double number_of(const json& doc, const char* key, const std::string& file) {
  if (!doc.contains(key) || !doc[key].is_number())
    throw InputError(file, 0, std::string(key) + ": expected a number");
  return doc[key].get<double>();
}

}  // namespace

TruthFrameLight Truth::light(std::size_t i) const {
  if (i < per_frame.size()) return per_frame[i];
  return {E_sun_perp, ratio_sun_over_sky};
}

bool has_truth(const fs::path& dir) { return fs::exists(dir / "truth.json"); }

Truth read_truth(const fs::path& dir) {
  const std::string file = (dir / "truth.json").string();
  std::ifstream in(file);
  if (!in) throw InputError(file, 0, "cannot open");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError(file, 0, std::string("invalid JSON: ") + e.what());
  }
  Truth t;
  t.dir = dir;
  t.sun_present = doc.value("sun_present", true);
  t.sun_azimuth_deg = number_of(doc, "sun_azimuth_deg", file);
  t.sun_elevation_deg = number_of(doc, "sun_elevation_deg", file);
  t.sun_elevation_geometric_deg = doc.value("sun_elevation_geometric_deg", t.sun_elevation_deg);
  const Rgb s = rgb_of(doc, "sun_direction_enu", file);
  t.sun_direction_enu = {s[0], s[1], s[2]};
  t.E_sun_perp = rgb_of(doc, "E_sun_perp_rgb", file);
  t.L_sky = rgb_of(doc, "L_sky_rgb", file);
  t.E_sky_horizontal = rgb_of(doc, "E_sky_horizontal_rgb", file);
  t.ratio_sun_over_sky = rgb_of(doc, "ratio_sun_over_sky_rgb", file);
  if (doc.contains("exposure") && doc["exposure"].is_object()) {
    const json& e = doc["exposure"];
    t.exposure_K = e.value("K", 1.0);
    if (e.contains("per_frame_factor"))
      for (const auto& f : e["per_frame_factor"]) t.exposure_factor.push_back(f.get<double>());
  }
  if (doc.contains("noise") && doc["noise"].is_object())
    t.noise_sigma_dn = doc["noise"].value("sigma_dn", 0.0);
  t.diff_lag_frames = doc.value("diff_lag_frames", 2);
  if (doc.contains("per_frame") && doc["per_frame"].is_array())
    for (const auto& f : doc["per_frame"]) {
      TruthFrameLight l;
      l.E_sun_perp = rgb_of(f, "E_sun_perp_rgb", file);
      l.ratio_sun_over_sky = rgb_of(f, "ratio_sun_over_sky_rgb", file);
      t.per_frame.push_back(l);
    }
  if (doc.contains("camera_R_world_from_camera_per_frame"))
    for (const auto& r : doc["camera_R_world_from_camera_per_frame"]) {
      cv::Matx33d R;
      if (!r.is_array() || r.size() != 9)
        throw InputError(file, 0, "camera_R_world_from_camera_per_frame: expected arrays of 9 numbers");
      for (int k = 0; k < 9; ++k) R.val[k] = r[static_cast<std::size_t>(k)].get<double>();
      t.R_world_from_camera_per_frame.push_back(R);
    }
  t.has_wet = fs::is_directory(dir / "truth" / "wet");
  return t;
}

cv::Mat truth_depth_m(const Truth& truth, std::size_t i) {
  const fs::path p = truth.dir / "truth" / "depth_mm" / frame_png(i);
  if (!fs::exists(p)) return {};
  const cv::Mat raw = read_png(p);
  if (raw.type() != CV_16UC1) throw InputError(p.string(), 0, "expected a 16-bit depth PNG");
  cv::Mat out(raw.size(), CV_32F);
  for (int y = 0; y < raw.rows; ++y)
    for (int x = 0; x < raw.cols; ++x) {
      const auto v = raw.at<std::uint16_t>(y, x);
      out.at<float>(y, x) = v == 0 ? NAN : static_cast<float>(v) * 0.001f;
    }
  return out;
}

cv::Mat truth_normals(const Truth& truth, std::size_t i) {
  const fs::path p = truth.dir / "truth" / "normal" / frame_png(i);
  if (!fs::exists(p)) return {};
  const cv::Mat raw = read_png(p);  // BGR on read
  if (raw.type() != CV_16UC3) throw InputError(p.string(), 0, "expected a 16-bit RGB normal PNG");
  cv::Mat out(raw.size(), CV_32FC3);
  for (int y = 0; y < raw.rows; ++y)
    for (int x = 0; x < raw.cols; ++x) {
      const auto v = raw.at<cv::Vec3w>(y, x);
      if (v[0] == 0 && v[1] == 0 && v[2] == 0) {
        out.at<cv::Vec3f>(y, x) = {NAN, NAN, NAN};
        continue;
      }
      cv::Vec3f n(v[2] / 65535.0f * 2 - 1, v[1] / 65535.0f * 2 - 1, v[0] / 65535.0f * 2 - 1);
      out.at<cv::Vec3f>(y, x) = n / std::max(1e-6f, static_cast<float>(cv::norm(n)));
    }
  return out;
}

cv::Mat truth_mask(const Truth& truth, const char* name, std::size_t i) {
  const fs::path p = truth.dir / "truth" / name / frame_png(i);
  if (!fs::exists(p)) return {};
  return read_png(p, PngPixels::Grey8) > 127;
}

cv::Mat truth_vsky(const Truth& truth) {
  const fs::path p = truth.dir / "truth" / "vsky.png";
  if (!fs::exists(p)) return {};
  const cv::Mat raw = read_png(p);
  if (raw.depth() != CV_16U) throw InputError(p.string(), 0, "expected a 16-bit V_sky PNG");
  cv::Mat grey = raw;
  if (raw.channels() != 1) cv::extractChannel(raw, grey, 0);
  cv::Mat out;
  grey.convertTo(out, CV_32F, 1.0 / 65535.0);
  // Where the scene has no surface (sky), V_sky is undefined.
  const cv::Mat depth0 = truth_depth_m(truth, 0);
  if (!depth0.empty())
    for (int y = 0; y < out.rows; ++y)
      for (int x = 0; x < out.cols; ++x)
        if (std::isnan(depth0.at<float>(y, x))) out.at<float>(y, x) = NAN;
  return out;
}

}  // namespace probeless
