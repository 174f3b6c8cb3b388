// recording.json <-> Rig. Strict about what the format requires, tolerant of
// unknown keys (recording-v1: "Unknown keys are ignored").
#include "probeless/recording.hpp"
#include "recording/json_util.hpp"

#include <nlohmann/json.hpp>

#include <cmath>

namespace probeless {

using nlohmann::json;

namespace {

CameraResponse parse_response(const json& value, const JsonContext& ctx) {
  CameraResponse r;
  if (value.is_string()) {
    const auto s = value.get<std::string>();
    if (s == "linear") {
      r.kind = CameraResponse::Kind::Linear;
    } else if (s == "srgb") {
      r.kind = CameraResponse::Kind::Srgb;
    } else {
      ctx.fail("camera.response: unknown response \"" + s +
               "\" (expected \"linear\", \"srgb\" or a gamma exponent)");
    }
  } else if (value.is_number()) {
    r.kind = CameraResponse::Kind::Gamma;
    r.gamma = value.get<double>();
    if (!(r.gamma > 0.0) || !std::isfinite(r.gamma))
      ctx.fail("camera.response: gamma exponent must be a positive number");
  } else {
    ctx.fail("camera.response: expected a string or a number");
  }
  return r;
}

}  // namespace

Rig parse_rig_json(const std::string& text, const std::string& file) {
  const JsonContext ctx{file, 0, ""};
  const json doc = parse_json_text(text, file, 0);
  if (!doc.is_object()) ctx.fail("expected a JSON object");
  if (doc.contains("format") && doc["format"] != "illum-recording")
    ctx.fail("format: expected \"illum-recording\"");
  const double version = require_number(doc, "version", ctx);
  if (version != 1.0)
    ctx.fail("version: unsupported recording version " + doc["version"].dump() +
             " (this reader knows version 1)");

  Rig rig;
  const json& cam = require_object(doc, "camera", ctx);
  const JsonContext cctx = ctx.within("camera");
  rig.camera.model = optional_string(cam, "model", "", cctx);
  rig.camera.width = require_int(cam, "width", cctx);
  rig.camera.height = require_int(cam, "height", cctx);
  if (rig.camera.width <= 0 || rig.camera.height <= 0) cctx.fail("width/height must be positive");
  rig.camera.rectified = optional_bool(cam, "rectified", true, cctx);
  rig.camera.fx = require_positive(cam, "fx", cctx);
  rig.camera.fy = require_positive(cam, "fy", cctx);
  rig.camera.cx = require_number(cam, "cx", cctx);
  rig.camera.cy = require_number(cam, "cy", cctx);
  rig.camera.baseline_m = require_positive(cam, "baseline_m", cctx);
  if (!cam.contains("response")) cctx.fail("response: missing");
  rig.camera.response = parse_response(cam["response"], ctx);

  if (doc.contains("disparity") && !doc["disparity"].is_null()) {
    const json& d = require_object(doc, "disparity", ctx);
    const JsonContext dctx = ctx.within("disparity");
    DisparityEncoding enc;
    enc.scale = require_positive(d, "scale", dctx);
    enc.invalid = d.contains("invalid") ? require_int(d, "invalid", dctx) : 0;
    rig.disparity = enc;
  }

  const json& pose = require_object(doc, "pose", ctx);
  const JsonContext pctx = ctx.within("pose");
  const auto R = require_numbers(pose, "R_world_from_camera", 9, pctx);
  for (int i = 0; i < 9; ++i) rig.pose.R_world_from_camera.val[i] = R[static_cast<std::size_t>(i)];
  const cv::Matx33d RtR = rig.pose.R_world_from_camera.t() * rig.pose.R_world_from_camera;
  if (cv::norm(RtR - cv::Matx33d::eye()) > 1e-3 || cv::determinant(rig.pose.R_world_from_camera) < 0)
    pctx.fail("R_world_from_camera: not a rotation matrix (R^T R != I or det < 0)");
  const auto p = require_numbers(pose, "camera_position_m", 3, pctx);
  rig.pose.camera_position_m = {p[0], p[1], p[2]};

  const json& site = require_object(doc, "site", ctx);
  const JsonContext sctx = ctx.within("site");
  rig.site.latitude_deg = require_number(site, "latitude_deg", sctx);
  rig.site.longitude_deg = require_number(site, "longitude_deg", sctx);
  rig.site.height_m = site.contains("height_m") ? require_number(site, "height_m", sctx) : 0.0;
  if (std::abs(rig.site.latitude_deg) > 90) sctx.fail("latitude_deg: outside [-90, 90]");
  if (std::abs(rig.site.longitude_deg) > 180) sctx.fail("longitude_deg: outside [-180, 180]");
  return rig;
}

std::string rig_to_json(const Rig& rig) {
  json cam = {{"model", rig.camera.model},
              {"width", rig.camera.width},
              {"height", rig.camera.height},
              {"rectified", rig.camera.rectified},
              {"fx", rig.camera.fx},
              {"fy", rig.camera.fy},
              {"cx", rig.camera.cx},
              {"cy", rig.camera.cy},
              {"baseline_m", rig.camera.baseline_m}};
  switch (rig.camera.response.kind) {
    case CameraResponse::Kind::Linear:
      cam["response"] = "linear";
      break;
    case CameraResponse::Kind::Srgb:
      cam["response"] = "srgb";
      break;
    case CameraResponse::Kind::Gamma:
      cam["response"] = rig.camera.response.gamma;
      break;
  }
  json R = json::array();
  for (int i = 0; i < 9; ++i) R.push_back(rig.pose.R_world_from_camera.val[i]);
  json doc = {
      {"format", "illum-recording"},
      {"version", 1},
      {"camera", cam},
      {"pose",
       {{"R_world_from_camera", R},
        {"camera_position_m",
         {rig.pose.camera_position_m[0], rig.pose.camera_position_m[1], rig.pose.camera_position_m[2]}}}},
      {"site",
       {{"latitude_deg", rig.site.latitude_deg},
        {"longitude_deg", rig.site.longitude_deg},
        {"height_m", rig.site.height_m}}}};
  if (rig.disparity)
    doc["disparity"] = {{"scale", rig.disparity->scale}, {"invalid", rig.disparity->invalid}};
  return doc.dump(2) + "\n";
}

}  // namespace probeless
