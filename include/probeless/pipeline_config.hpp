// The pipeline's knobs, the named presets that set them, and their TOML form.
//
// Users trade speed for accuracy. A preset is a documented set of knobs
// (docs/presets.md); any knob can also be set on its own in the [pipeline.*]
// tables of the config file, overriding the preset:
//
//   [pipeline]
//   preset = "balanced"        # fast | balanced | accurate
//   [pipeline.disparity]
//   method = "sgbm"            # override one knob
#pragma once

#include <toml++/toml.h>

#include <optional>
#include <string>
#include <vector>

namespace probeless {

struct PipelineConfig {
  std::string preset = "balanced";

  // [pipeline] threads: frames in flight on this many cores. The frame-local
  // work of the next frames (linearise, disparity, depth, normals) runs while
  // the current frame finishes; 1 runs each frame to its end before the next.
  // Results are the same for every value.
  int threads = 2;

  // [pipeline.response] camera response thresholds, fractions of full scale.
  double saturation_level = 250.0 / 255.0;
  double dark_level = 8.0 / 255.0;

  // [pipeline.disparity]
  std::string disparity_source = "auto";       // auto (camera if supplied, else compute) | camera | compute
  std::string disparity_method = "sgbm_3way";  // bm | sgbm | sgbm_hh | sgbm_3way
  int num_disparities = 96;                    // search range in full-resolution pixels
  // Search only the range the static scene needs (its nearest surface plus a
  // margin; widened again for anything nearer), never more than num_disparities.
  // Off by default: on the public scenes it moves the k errors by their
  // per-frame swing and the 2-sigma coverage below its floor (docs/presets.md).
  bool adaptive_range = false;
  int block_size = 5;             // matching window (odd)
  bool lr_check = true;           // left-right consistency check
  bool wls_filter = false;        // edge-aware WLS densification (geometry.hpp, DisparityConfig::wls)
  double processing_scale = 1.0;  // disparity/geometry resolution factor (0.25 .. 1)

  // [pipeline.normals]
  double normal_gravity_snap_deg = 15;  // level ground / plumb walls prior (0 = off)
  int normal_max_radius = 64;           // largest plane-fit window half-size (px); shrinks at depth edges

  // [pipeline.vsky]
  int vsky_directions = 48;           // hemisphere directions per point
  int vsky_steps = 32;                // march steps per direction
  double vsky_max_distance_m = 40.0;  // march length
  std::string vsky_update =
      "on_change";  // on_change (cache, recompute when pose/depth changes) | every_frame
  // on_change: an update of the static maps starts at most once in this many
  // seconds of frame time (the static depth settles over seconds: 30 s for
  // something new standing in view), so their cost is bounded per second, not
  // per frame
  double vsky_min_interval_s = 2.0;
  // on_change: the frame that takes an update's maps is the first at least
  // this many seconds of frame time after the frame that started it (and two
  // frames after it): the update runs beside the frames for that long before
  // a frame waits for it, and the maps it reports are that much older
  double vsky_join_after_s = 1.0;

  // [pipeline.shadow]
  double shadow_lag_s = 0.5;             // differencing lag
  double shadow_lag_tolerance_s = 0.13;  // accept a reference within lag +- tolerance

  // [pipeline.estimate]
  int max_votes = 4000;            // vote subsampling: at most this many samples per frame
  int accumulator_bins = 256;      // Hough bins along log k
  bool robust_refinement = true;   // Ceres refinement of the peak
  double temporal_window_s = 2.0;  // evidence forgetting time constant
  bool indirect_light = true;      // gather interreflected light for shadow samples
  bool gradient_sky = true;        // allow the elevation-gradient sky model
  int gather_directions = 32;      // hemisphere directions for per-sample V_sky / indirect
  double gather_scale = 0.5;       // resolution of the maps that per-sample gathering marches
  // The shadowed pixel's gather takes the moving object's radiance towards
  // its shadow (its unsunlit side, under the last estimate's k) for the image's.
  // Off: alone it moves k both ways over the public scenes (docs/estimator.md,
  // "Wet-glossy-square's gathered G").
  bool occluder_unsunlit = false;
  // The gather's rays take light from the front of a surface only: one that
  // meets a back face (n.d > sin(back_face_margin_deg)) marches on past it
  // (docs/estimator.md, "Front faces only"). gather_sky_front_faces: V_sky,
  // M and the hidden sky of the samples pass back faces too.
  bool gather_front_faces = false;
  double back_face_margin_deg = 5.0;
  bool gather_sky_front_faces = false;
  // The albedo a fixed level of G rests on (EstimatorConfig::albedo_prior).
  double albedo_prior = 0.25;
  // Relative 1-sigma of the V_sky error every pixel shares (a stereo depth
  // bias, the hemisphere's sampling): it moves k one to one and no ratio of
  // the frame reveals it, so it enters k's published sigma as a floor.
  double vsky_rel_sigma = 0.08;
  // Levenberg-Marquardt steps per fit at most
  // (EstimatorConfig::refine_max_iterations).
  int refine_max_iterations = 20;

  // [pipeline.sun]
  bool refraction = true;
  double pressure_hpa = 1010.0;
  double temperature_c = 10.0;
  std::optional<double> delta_t_s;  // TT - UT1 override

  // [pipeline.pan_tilt] mount calibration (see pose.hpp)
  double pan_offset_deg = 0.0;           // added to the pan encoder reading
  double tilt_offset_deg = 0.0;          // added to the tilt encoder reading
  double pan_axis_tilt_east_deg = 0.0;   // pan axis leaning from Up towards East
  double pan_axis_tilt_north_deg = 0.0;  // pan axis leaning from Up towards North
  double tilt_axis_yaw_deg = 0.0;        // tilt axis turned from camera x about camera y
  double tilt_axis_roll_deg = 0.0;       // tilt axis turned from camera x about camera z
  double north_offset_deg = 0.0;         // rig zero to true north (e.g. magnetic declination)

  // Not a file knob: hand each frame's image and static geometry on in
  // FrameReport::scene (for the HTTP endpoint's scene mesh and frame).
  bool keep_scene = false;
};

// The named presets: "fast", "balanced", "accurate". Throws std::invalid_argument
// naming the unknown preset and the known ones.
PipelineConfig preset_config(const std::string& name);
std::vector<std::string> preset_names();

// Reads the [pipeline] table (and its sub-tables) of a config file: the preset
// first, then every explicitly given knob. Unknown keys and wrong types are
// InputErrors naming the file, the line and the key. A missing [pipeline] table
// gives the balanced preset.
PipelineConfig parse_pipeline_config(const toml::table& root, const std::string& file);

// Checks ranges and names (method, source, update policy); throws
// std::invalid_argument naming the key.
void validate(const PipelineConfig& config);

}  // namespace probeless
