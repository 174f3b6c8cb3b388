// truth.json of a synthetic recording (truth-v1 keys, as in the courtyard demo).
#include "probeless/time.hpp"
#include "synth/truth_writer.hpp"

#include <cmath>
#include <numbers>

namespace probeless::synth {

namespace {

using nlohmann::json;

json vec(const cv::Vec3d& v) { return json::array({v[0], v[1], v[2]}); }

json row_major(const cv::Matx33d& R) {
  json a = json::array();
  for (int i = 0; i < 9; ++i) a.push_back(R.val[i]);
  return a;
}

const char* material_name(Material m) {
  switch (m) {
    case Material::Asphalt:
      return "asphalt";
    case Material::Brick:
      return "brick";
    case Material::Wood:
      return "wood";
    case Material::Cloth:
      return "cloth";
    case Material::Skin:
      return "skin";
  }
  return "?";
}

json lights_at(const TruthSummary& t, double sun_factor) {
  const SynthConfig& c = *t.config;
  cv::Vec3d e_sun = t.sun.present ? c.sun_irradiance_rgb * sun_factor : cv::Vec3d(0, 0, 0);
  const cv::Vec3d e_sky = c.sky_radiance_rgb * (std::numbers::pi * t.sky_horizontal);
  cv::Vec3d ratio;
  for (int k = 0; k < 3; ++k) ratio[k] = e_sky[k] > 0 ? e_sun[k] / e_sky[k] : 0.0;
  return {{"E_sun_perp_rgb", vec(e_sun)}, {"ratio_sun_over_sky_rgb", vec(ratio)}};
}

// The site, the sun and the light of frame 0 (with the sky's shape).
void put_site_and_light(json& j, const TruthSummary& t) {
  const SynthConfig& c = *t.config;
  const json frame0 = lights_at(t, t.sun_factors.empty() ? 1.0 : t.sun_factors[0]);
  const cv::Vec3d e_sky = c.sky_radiance_rgb * (std::numbers::pi * t.sky_horizontal);
  const double sin_el = std::max(0.0, t.sun.direction_enu[2]);
  cv::Vec3d e_sun_horizontal;
  for (int k = 0; k < 3; ++k) e_sun_horizontal[k] = frame0["E_sun_perp_rgb"][k].get<double>() * sin_el;

  j["case"] = "probeless-synth";
  j["site"] = {{"latitude_deg", c.site.latitude_deg},
               {"longitude_deg", c.site.longitude_deg},
               {"height_m", c.site.height_m}};
  j["t_first_frame"] = format_iso8601_utc(c.t_first, 3);
  j["frame_count"] = c.frames;
  j["frame_interval_s"] = c.interval_s;
  j["diff_lag_frames"] = t.diff_lag_frames;
  j["sun_present"] = t.sun.present;
  j["sun_azimuth_deg"] = t.sun.azimuth_deg;
  j["sun_elevation_deg"] = t.sun.elevation_deg;
  j["sun_elevation_geometric_deg"] = t.sun.elevation_geometric_deg;
  j["sun_direction_enu"] = vec(t.sun.direction_enu);
  j["sun_angular_diameter_deg"] = 0.0;
  j["sun_note"] = "a point sun, fixed at the first frame's position for the whole recording";
  j["E_sun_perp_rgb"] = frame0["E_sun_perp_rgb"];
  j["L_sky_rgb"] = vec(c.sky_radiance_rgb);
  j["sky_shape"] = {{"horizon", c.sky_horizon},
                    {"circumsolar", c.sky_circumsolar},
                    {"power", c.sky_circumsolar_power},
                    {"horizontal_factor", t.sky_horizontal},
                    {"model",
                     "L(d) = L_sky * (1 + horizon*(1 - d_z)) * (1 + circumsolar*max(0, d.s)^power) above "
                     "the horizon; E_sky_horizontal = pi * L_sky * horizontal_factor; truth/vsky.png stays "
                     "the view factor of a uniform sky"}};
  j["E_sky_horizontal_rgb"] = vec(e_sky);
  j["ratio_sun_over_sky_rgb"] = frame0["ratio_sun_over_sky_rgb"];
  j["E_sun_horizontal_rgb"] = vec(e_sun_horizontal);
  j["units_note"] =
      "renderer units, consistent: a white Lambertian horizontal surface renders as "
      "(E_sun_perp*max(0,n.s)*lit + pi*L_sky*V_sky)/pi; only ratios matter to the estimator";
}

// How linear radiance became 8-bit pixels: exposure per frame and noise.
void put_image_formation(json& j, const TruthSummary& t) {
  const SynthConfig& c = *t.config;
  bool exposure_changes = false;
  for (double f : t.exposure_factors) exposure_changes |= f != t.exposure_factors.front();
  j["exposure"] = {{"K", t.K},
                   {"per_frame_factor", t.exposure_factors},
                   {"model",
                    "pixel_8bit = round(255*srgb_oetf(clip(K*per_frame_factor[i]*L,0,1)) + noise); "
                    "left and right share the factor of each frame"},
                   {"auto_exposure_changes", exposure_changes}};
  j["noise"] = {{"sigma_dn", c.noise_sigma_dn},
                {"model", c.noise_sigma_dn > 0 ? "Gaussian, independent per pixel, channel, view and frame, "
                                                 "added before rounding, clamped to 0..255"
                                               : "none added (only sky-sampling noise and 8-bit rounding)"}};
  j["saturated_fraction_left"] = t.saturated_fraction_left;
  j["ephemeris"] = {{"position", t.sun.ephemeris}};
}

// What changes over the recording: the sun (clouds) and the pan-tilt pose.
void put_changes(json& j, const TruthSummary& t) {
  const SynthConfig& c = *t.config;
  json steps = json::array();
  for (const FrameFactor& s : c.clouds) steps.push_back({{"frame", s.frame}, {"sun_factor", s.factor}});
  if (!c.clouds.empty()) {
    j["sun_changes"] = steps;
    json per_frame = json::array();
    for (double f : t.sun_factors) per_frame.push_back(lights_at(t, f));
    j["per_frame"] = per_frame;
  } else {
    j["sun_changes"] = nullptr;
    j["per_frame"] = nullptr;
  }
  if (c.pan_tilt) {
    json Rs = json::array(), pt = json::array();
    for (const auto& R : t.R_world_from_camera) Rs.push_back(row_major(R));
    for (const auto& p : t.pan_tilt) pt.push_back({{"pan_deg", p.pan_deg}, {"tilt_deg", p.tilt_deg}});
    j["camera_R_world_from_camera_per_frame"] = Rs;
    j["pan_tilt_per_frame"] = pt;
  }
}

// The renderer's method and the left camera.
void put_renderer_and_camera(json& j, const TruthSummary& t) {
  const SynthConfig& c = *t.config;
  j["renderer"] = {
      {"program", "probeless synth"},
      {"seed", c.seed},
      {"method",
       std::string("one ray per pixel centre; point sun with shadow rays; uniform sky above the "
                   "horizon, visibility by stratified cosine-weighted hemisphere samples with a "
                   "fixed pattern per pixel; ") +
           (c.interreflection ? "one bounce of interreflection from the static surfaces (sun with a shadow "
                                "ray and open sky on the bounce point; the walker neither receives nor "
                                "sends it)"
                              : "no interreflection")},
      {"sky_samples", t.sky_samples},
      {"occluder_sky_samples", t.occluder_sky_samples},
      {"indirect_samples", c.interreflection ? c.indirect_samples : 0},
      {"max_bounces", c.interreflection ? 1 : 0},
      {"white_surfaces", c.white_surfaces}};

  const Pose& pose = t.rig.pose;
  j["camera_left"] = {{"fx", t.rig.camera.fx},
                      {"cx", t.rig.camera.cx},
                      {"cy", t.rig.camera.cy},
                      {"baseline_m", t.rig.camera.baseline_m},
                      {"R_world_from_camera", row_major(pose.R_world_from_camera)},
                      {"camera_position_m", vec(pose.camera_position_m)},
                      {"height_m", c.camera_height_m},
                      {"pitch_down_deg", c.pitch_down_deg},
                      {"view_azimuth_deg", c.view_azimuth_deg}};
}

// The static scene's boxes and materials.
void put_scene(json& j, const TruthSummary& t) {
  json boxes = json::array();
  for (const SceneBox& b : t.scene.boxes)
    boxes.push_back({{"name", b.name},
                     {"id", b.id},
                     {"kind", "box"},
                     {"material", material_name(b.material)},
                     {"base_centre_enu", vec(b.box.base_centre)},
                     {"size_m", vec(b.box.size)},
                     {"yaw_enu_deg", b.box.yaw_rad * 180.0 / std::numbers::pi},
                     {"note",
                      "box extends +-size/2 along its local x,y (rotated by yaw about Up, "
                      "counter-clockwise from East) and 0..size_z in Up"}});
  j["scene"] = {{"ground", "plane z=0, infinite"},
                {"ground_material", "asphalt"},
                {"object_ids",
                 {{"0", "sky / nothing"},
                  {"1", "ground"},
                  {"2", "wall"},
                  {"3", "box"},
                  {"100", "moving occluder"},
                  {"200+j", "wet patch j"}}},
                {"static_boxes", boxes},
                {"materials",
                 "all Lambertian, procedural textures (albedo 0.05..0.65), or white (1.0) when "
                 "renderer.white_surfaces"}};
}

// What moves or changes in the scene: the walker and the wet patches.
void put_movers(json& j, const TruthSummary& t) {
  const SynthConfig& c = *t.config;
  if (t.scene.has_walker) {
    const Walker& w = t.scene.walker;
    const double length = cv::norm(w.end - w.start);
    j["occluder"] = {
        {"shape",
         "vertical capsule body (radius 0.2 m, 0..1.55 m) + head sphere (radius 0.11 m), 1.74 m tall"},
        {"start_enu", vec(w.start)},
        {"end_enu", vec(w.end)},
        {"speed_m_s", c.frames > 1 ? length / ((c.frames - 1) * c.interval_s) : 0.0},
        {"motion",
         "straight line, constant speed, position at frame i = start + (end-start)*i/(frame_count-1)"}};
  } else {
    j["occluder"] = nullptr;
  }
  json wet = json::array();
  for (std::size_t k = 0; k < t.scene.wet.size(); ++k) {
    const WetPatch& p = t.scene.wet[k];
    wet.push_back({{"id", kIdWetBase + static_cast<int>(k)},
                   {"shape", "disc on the ground"},
                   {"centre_enu", vec(p.centre)},
                   {"radius_m", p.radius_m},
                   {"albedo_factor", p.albedo_factor},
                   {"first_frame", p.first_frame},
                   {"note", "grey albedo darkening (all channels times albedo_factor), not a shadow"}});
  }
  j["wet_patches"] = wet;
}

// What each per-pixel truth image holds.
void put_truth_images(json& j) {
  j["truth_images"] = {
      {"depth_mm/NNNNNN.png",
       "16-bit planar depth along the left optical axis (camera z) in mm; 0 = sky; "
       "clipped at 65535"},
      {"normal/NNNNNN.png", "16-bit RGB world-ENU unit normal, encoded (n+1)/2*65535; (0,0,0) = sky"},
      {"sun_shadow/NNNNNN.png",
       "8-bit, 255 where the surface point is not lit directly by the sun (shadow "
       "ray blocked, facing away, or no sun)"},
      {"occluder/NNNNNN.png", "8-bit, 255 where the left pixel sees the moving occluder"},
      {"dynamic_shadow/NNNNNN.png",
       "8-bit, frames i >= diff_lag_frames: sun_shadow[i] and not "
       "sun_shadow[i-lag] and not occluder[i]"},
      {"wet/NNNNNN.png", "8-bit, 255 where the pixel sees an active wet patch (only with wet patches)"},
      {"vsky.png",
       "16-bit cosine-weighted sky view factor of the static scene at frame 0's pose (no "
       "occluder), value*65535; the same values shade the static pixels"},
      {"object_id.png", "8-bit object id of the static scene at frame 0's pose (ids above)"}};
}

}  // namespace

int diff_lag_frames(double interval_s) {
  return std::max(1, static_cast<int>(std::lround(0.5 / interval_s)));
}

json truth_json(const TruthSummary& t) {
  json j;
  put_site_and_light(j, t);
  put_image_formation(j, t);
  put_changes(j, t);
  put_renderer_and_camera(j, t);
  put_scene(j, t);
  put_movers(j, t);
  put_truth_images(j);
  return j;
}

}  // namespace probeless::synth
