// The JSON objects of the protocol (docs/protocol.md). Field names follow
// WebXR's XRLightProbe / ARCore's LightEstimate where one exists.
#include "probeless/publish.hpp"

#include <cmath>

namespace probeless::publish {
namespace {

using nlohmann::json;

constexpr const char* kTotalLight = "sun+sky+ground";
constexpr const char* kAmbientLight = "sky+ground";

json vec(const cv::Vec3d& v) {
  return json::array({finite_or_null(v[0]), finite_or_null(v[1]), finite_or_null(v[2])});
}
json rgb(const Rgb& v) {
  return json::array({finite_or_null(v[0]), finite_or_null(v[1]), finite_or_null(v[2])});
}

json sh_object(const std::array<float, 27>& sh, VectorFrame frame, const char* light) {
  const bool yup = frame == VectorFrame::Yup;
  const std::array<float, 27> coeffs = yup ? sh_enu_to_yup(sh) : sh;
  json list = json::array();
  for (float c : coeffs) list.push_back(finite_or_null(c));
  return json{{"order", 2},
              {"basis", "real_orthonormal"},
              {"index", "l*(l+1)+m"},
              {"layout", "rgb_interleaved"},
              {"quantity", "radiance"},
              {"light", light},
              {"frame", yup ? "yup" : "enu"},
              {"coefficients", std::move(list)}};
}

}  // namespace

json finite_or_null(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

json illumination_to_json(const Illumination& il, VectorFrame frame) {
  cv::Vec3d sun = il.sun_direction_enu;
  if (frame == VectorFrame::Yup) sun = enu_to_yup(sun);
  if (frame == VectorFrame::Camera) sun = il.sun_direction_camera;
  json sh = sh_object(il.sh_enu, frame, kTotalLight);
  json ambient = sh_object(il.sh_ambient_enu, frame, kAmbientLight);
  json j{{"valid", il.valid},
         {"reason", il.reason},
         {"model", to_string(il.model)},
         {"frame", to_string(frame)},
         {"sun_present", il.sun_presence == SunPresence::Unknown ? json(nullptr) : json(il.sun_present)},
         {"sun_above_horizon", il.sun_above_horizon},
         {"primaryLightDirection", vec(sun)},
         {"primaryLightIntensity", rgb(il.sun_irradiance)},
         {"sun_azimuth_deg", finite_or_null(il.sun_azimuth_deg)},
         {"sun_elevation_deg", finite_or_null(il.sun_elevation_deg)},
         {"sun_radiance", rgb(il.sun_radiance)},
         {"sky_irradiance", rgb(il.sky_irradiance)},
         {"sky_radiance", rgb(il.sky_radiance)},
         {"sky_gradient", finite_or_null(il.sky_gradient)},
         {"ratio_sun_over_sky", rgb(il.ratio_sun_over_sky)},
         {"ratio_uncertainty", rgb(il.ratio_uncertainty)},
         {"shadow_intensity", finite_or_null(il.shadow_intensity)},
         {"ground_albedo", rgb(il.ground_albedo)},
         {"ground_radiance", rgb(il.ground_radiance)},
         // WebXR and ARCore mean the SH beside a primary (directional) light.
         {"sphericalHarmonicsCoefficients", ambient["coefficients"]},
         {"sh", sh},
         {"sh_total", std::move(sh)},
         {"sh_ambient", std::move(ambient)},
         {"confidence", finite_or_null(il.confidence)},
         {"votes", il.votes},
         {"inliers", il.inliers},
         {"stale", il.stale},
         {"age_s", finite_or_null(il.age_s)}};
  return j;
}

json illum_message(const PublishedReport& r, VectorFrame frame) {
  const Illumination& il = r.report.illumination;
  json j{{"class", "ILLUM"},
         {"frame_index", il.frame_index},
         {"time", format_iso8601_utc(il.t, 3)},
         {"host_time", format_iso8601_utc(r.host_time, 3)},
         {"latency_ms", finite_or_null(r.latency_ms)},
         {"processing_ms", finite_or_null(r.processing_ms)}};
  json timings = json::object();
  for (const auto& [stage, ms] : r.report.timings_ms) timings[stage] = finite_or_null(ms);
  j["timings_ms"] = std::move(timings);
  if (!r.report.warning.empty()) j["warning"] = r.report.warning;
  j.update(illumination_to_json(il, frame));
  return j;
}

json no_illum_message(VectorFrame frame) {
  Illumination none;
  none.reason = "no frame processed yet";
  json j{{"class", "ILLUM"},
         {"frame_index", nullptr},
         {"time", nullptr},
         {"host_time", nullptr},
         {"latency_ms", nullptr}};
  j.update(illumination_to_json(none, frame));
  return j;
}

json status_message(const StatusInfo& s) {
  return json{
      {"class", "STATUS"},
      {"source_state", to_string(s.source_state)},
      {"source", s.source},
      {"fps", finite_or_null(s.fps)},
      {"latency_ms", finite_or_null(s.latency_ms)},
      {"frames_captured", s.frames_captured},
      {"frames_processed", s.frames_processed},
      {"frames_published", s.frames_published},
      {"dropped",
       json{{"capture", s.dropped_capture}, {"publish", s.dropped_publish}, {"clients", s.client_drops}}},
      {"source_errors", s.source_errors},
      {"clients", s.clients},
      {"watchers", s.watchers},
      {"clients_disconnected_slow", s.clients_disconnected_slow},
      {"accept_errors", s.accept_errors},
      {"uptime_s", finite_or_null(s.uptime_s)}};
}

json version_message() {
  return json{{"class", "VERSION"},
              {"release", PROBELESS_VERSION},
              {"proto", std::to_string(kProtoMajor) + "." + std::to_string(kProtoMinor)},
              {"proto_major", kProtoMajor},
              {"proto_minor", kProtoMinor}};
}

json error_message(std::string_view what) { return json{{"class", "ERROR"}, {"message", std::string(what)}}; }

std::string to_line(const nlohmann::json& message) {
  // Replace invalid UTF-8 (e.g. echoed garbage) instead of throwing.
  std::string line = message.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  line += '\n';
  return line;
}

}  // namespace probeless::publish
