#include "probeless/stage_configs.hpp"

#include <algorithm>
#include <cmath>

namespace probeless {

ResponseConfig response_config(const PipelineConfig& c) { return {c.saturation_level, c.dark_level}; }

DisparityConfig disparity_config(const PipelineConfig& c) {
  DisparityConfig d;
  if (c.disparity_method == "bm")
    d.method = DisparityConfig::Method::BM;
  else if (c.disparity_method == "sgbm")
    d.method = DisparityConfig::Method::SGBM;
  else if (c.disparity_method == "sgbm_hh")
    d.method = DisparityConfig::Method::SGBM_HH;
  else
    d.method = DisparityConfig::Method::SGBM_3WAY;
  // processing_scale 1, 0.5, 0.25 -> match at full, half, quarter resolution.
  d.downscale = std::max(1, static_cast<int>(std::lround(1.0 / c.processing_scale)));
  d.num_disparities = c.num_disparities;
  d.block_size = c.block_size;
  d.lr_max_diff_px = c.lr_check ? 1 : -1;
  d.wls = c.wls_filter;
  return d;
}

NormalConfig normal_config(const PipelineConfig& c) {
  NormalConfig n;
  n.max_radius = c.normal_max_radius;
  n.gravity_snap_deg = c.normal_gravity_snap_deg;
  n.min_radius = std::min(1, n.max_radius);
  return n;
}

VskyConfig vsky_config(const PipelineConfig& c) {
  VskyConfig v;
  v.directions = c.vsky_directions;
  v.steps = c.vsky_steps;
  v.max_distance_m = static_cast<float>(c.vsky_max_distance_m);
  return v;
}

VskyConfig gather_config(const PipelineConfig& c) {
  VskyConfig v = vsky_config(c);
  v.directions = c.gather_directions;
  // Per-sample gathering marches fewer steps than the dense static V_sky: it
  // runs every frame, and its samples are averaged by the vote.
  v.steps = std::min(c.vsky_steps, 12);
  v.front_faces_only = c.gather_front_faces;
  v.back_face_margin_deg = static_cast<float>(c.back_face_margin_deg);
  v.sky_front_faces_only = c.gather_front_faces && c.gather_sky_front_faces;
  return v;
}

ShadowConfig shadow_config(const PipelineConfig& c) {
  ShadowConfig s;
  s.lag_s = c.shadow_lag_s;
  s.lag_tolerance_s = c.shadow_lag_tolerance_s;
  // Computed stereo is quantised (SGBM: 1/16 px) and a shadow moving over a
  // surface shifts its matches slightly: on noise-free images the data-derived
  // threshold collapses to its floor, so the floor must cover that jitter.
  s.min_disparity_change_px = 0.75;
  return s;
}

EstimatorConfig estimator_config(const PipelineConfig& c) {
  EstimatorConfig e;
  e.max_votes = c.max_votes;
  e.ratio_bins = c.accumulator_bins;
  e.robust_refinement = c.robust_refinement;
  e.window_s = c.temporal_window_s;
  e.use_indirect = c.indirect_light;
  e.allow_gradient_sky = c.gradient_sky;
  e.vsky_rel_sigma = c.vsky_rel_sigma;
  e.refine_max_iterations = c.refine_max_iterations;
  e.albedo_prior = c.albedo_prior;
  return e;
}

SolarOptions solar_options(const PipelineConfig& c) {
  SolarOptions s;
  s.refraction = c.refraction;
  s.pressure_hpa = c.pressure_hpa;
  s.temperature_c = c.temperature_c;
  s.delta_t_s = c.delta_t_s;
  return s;
}

PanTiltCalibration pan_tilt_calibration(const PipelineConfig& c) {
  PanTiltCalibration p;
  p.pan_offset_deg = c.pan_offset_deg;
  p.tilt_offset_deg = c.tilt_offset_deg;
  p.pan_axis_tilt_east_deg = c.pan_axis_tilt_east_deg;
  p.pan_axis_tilt_north_deg = c.pan_axis_tilt_north_deg;
  p.tilt_axis_yaw_deg = c.tilt_axis_yaw_deg;
  p.tilt_axis_roll_deg = c.tilt_axis_roll_deg;
  return p;
}

}  // namespace probeless
