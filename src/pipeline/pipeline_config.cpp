// Presets and the [pipeline] TOML tables.
#include "probeless/pipeline_config.hpp"

#include "pipeline/toml_fields.hpp"

#include <algorithm>
#include <stdexcept>

namespace probeless {

std::vector<std::string> preset_names() { return {"fast", "balanced", "accurate"}; }

PipelineConfig preset_config(const std::string& name) {
  PipelineConfig c;  // the struct's defaults are the balanced preset
  c.preset = name;
  if (name == "balanced") return c;
  if (name == "fast") {
    // Half-resolution 3-way SGBM (BM loses density on noisy scenes), few
    // hemisphere directions.
    c.disparity_method = "sgbm_3way";
    c.processing_scale = 0.5;
    c.block_size = 3;
    c.normal_max_radius = 64;  // smaller windows lose to correlated stereo noise (8 deg at 32)
    c.vsky_directions = 24;
    c.vsky_steps = 16;
    c.max_votes = 1500;
    c.accumulator_bins = 128;
    // Refinement stays on: without it G's level is the bin-accurate peak of
    // the line vote and k is 27 % off on courtyard-demo (9 % with it), for no
    // measurable time.
    c.gather_directions = 16;
    // Its half-resolution, 24-direction V_sky is ~1.37x balanced's error
    // against truth (vsky_mae, median and worst over the public scenes:
    // 0.125 vs 0.092, 0.220 vs 0.160), so the error every pixel shares is too.
    c.vsky_rel_sigma = 0.11;
    return c;
  }
  if (name == "accurate") {
    // Full-resolution 5-direction SGBM, dense hemisphere sampling. No WLS: it
    // bends planes (normals beyond 4 deg on a noisy scene, docs/geometry.md).
    c.disparity_method = "sgbm";
    c.processing_scale = 1.0;
    c.wls_filter = false;
    c.normal_max_radius = 96;
    c.vsky_directions = 96;
    c.vsky_steps = 48;
    c.max_votes = 12000;
    c.accumulator_bins = 512;
    c.gather_directions = 64;
    return c;
  }
  std::string known;
  for (const auto& n : preset_names()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown preset \"" + name + "\" (known: " + known + ")");
}

void validate(const PipelineConfig& c) {
  auto one_of = [](const std::string& key, const std::string& v, std::initializer_list<const char*> allowed) {
    for (const char* a : allowed)
      if (v == a) return;
    std::string list;
    for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
    throw std::invalid_argument(key + ": \"" + v + "\" is not one of " + list);
  };
  auto range = [](const std::string& key, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi))
      throw std::invalid_argument(key + ": " + std::to_string(v) + " outside [" + std::to_string(lo) + ", " +
                                  std::to_string(hi) + "]");
  };
  one_of("disparity.source", c.disparity_source, {"auto", "camera", "compute"});
  one_of("disparity.method", c.disparity_method, {"bm", "sgbm", "sgbm_hh", "sgbm_3way"});
  one_of("vsky.update", c.vsky_update, {"on_change", "every_frame"});
  range("response.saturation_level", c.saturation_level, 0.5, 1.0);
  range("response.dark_level", c.dark_level, 0.0, 0.5);
  range("threads", c.threads, 1, 64);
  range("disparity.num_disparities", c.num_disparities, 16, 512);
  range("disparity.block_size", c.block_size, 1, 51);
  if (c.block_size % 2 == 0) throw std::invalid_argument("disparity.block_size: must be odd");
  // Matching runs at an integer fraction of the image (stage_configs.cpp); other
  // scales would be rounded to one of these without saying so.
  if (c.processing_scale != 1.0 && c.processing_scale != 0.5 && c.processing_scale != 0.25)
    throw std::invalid_argument("disparity.processing_scale: " + std::to_string(c.processing_scale) +
                                " is not one of 1, 0.5, 0.25");
  range("normals.max_radius", c.normal_max_radius, 1, 256);
  range("normals.gravity_snap_deg", c.normal_gravity_snap_deg, 0, 45);
  range("vsky.directions", c.vsky_directions, 4, 1024);
  range("vsky.steps", c.vsky_steps, 2, 512);
  range("vsky.max_distance_m", c.vsky_max_distance_m, 0.1, 10000);
  range("vsky.min_interval_s", c.vsky_min_interval_s, 0.0, 3600);
  range("vsky.join_after_s", c.vsky_join_after_s, 0.0, 3600);
  range("shadow.lag_s", c.shadow_lag_s, 0.02, 60);
  range("shadow.lag_tolerance_s", c.shadow_lag_tolerance_s, 0.0, c.shadow_lag_s);
  range("estimate.max_votes", c.max_votes, 1, 1'000'000);
  range("estimate.accumulator_bins", c.accumulator_bins, 8, 65536);
  range("estimate.temporal_window_s", c.temporal_window_s, 0.0, 3600);
  range("estimate.gather_directions", c.gather_directions, 4, 1024);
  range("estimate.gather_scale", c.gather_scale, 0.1, 1.0);
  range("estimate.vsky_rel_sigma", c.vsky_rel_sigma, 0.0, 1.0);
  range("estimate.refine_max_iterations", c.refine_max_iterations, 1, 10000);
  range("estimate.back_face_margin_deg", c.back_face_margin_deg, 0.0, 89.0);
  range("estimate.albedo_prior", c.albedo_prior, 0.02, 1.0);
  range("sun.pressure_hpa", c.pressure_hpa, 0, 1200);
  range("sun.temperature_c", c.temperature_c, -90, 60);
}

namespace {

// Each [pipeline.<section>] table's keys, read into the config.
void read_response(TomlFields& f, PipelineConfig& c) {
  f.read("saturation_level", c.saturation_level);
  f.read("dark_level", c.dark_level);
}

void read_disparity(TomlFields& f, PipelineConfig& c) {
  f.read("source", c.disparity_source);
  f.read("method", c.disparity_method);
  f.read("num_disparities", c.num_disparities);
  f.read("adaptive_range", c.adaptive_range);
  f.read("block_size", c.block_size);
  f.read("lr_check", c.lr_check);
  f.read("wls_filter", c.wls_filter);
  f.read("processing_scale", c.processing_scale);
}

void read_normals(TomlFields& f, PipelineConfig& c) {
  f.read("max_radius", c.normal_max_radius);
  f.read("gravity_snap_deg", c.normal_gravity_snap_deg);
}

void read_vsky(TomlFields& f, PipelineConfig& c) {
  f.read("directions", c.vsky_directions);
  f.read("steps", c.vsky_steps);
  f.read("max_distance_m", c.vsky_max_distance_m);
  f.read("update", c.vsky_update);
  f.read("min_interval_s", c.vsky_min_interval_s);
  f.read("join_after_s", c.vsky_join_after_s);
}

void read_shadow(TomlFields& f, PipelineConfig& c) {
  f.read("lag_s", c.shadow_lag_s);
  f.read("lag_tolerance_s", c.shadow_lag_tolerance_s);
}

void read_estimate(TomlFields& f, PipelineConfig& c) {
  f.read("max_votes", c.max_votes);
  f.read("accumulator_bins", c.accumulator_bins);
  f.read("robust_refinement", c.robust_refinement);
  f.read("temporal_window_s", c.temporal_window_s);
  f.read("indirect_light", c.indirect_light);
  f.read("occluder_unsunlit", c.occluder_unsunlit);
  f.read("gather_front_faces", c.gather_front_faces);
  f.read("back_face_margin_deg", c.back_face_margin_deg);
  f.read("gather_sky_front_faces", c.gather_sky_front_faces);
  f.read("albedo_prior", c.albedo_prior);
  f.read("gradient_sky", c.gradient_sky);
  f.read("gather_directions", c.gather_directions);
  f.read("gather_scale", c.gather_scale);
  f.read("vsky_rel_sigma", c.vsky_rel_sigma);
  f.read("refine_max_iterations", c.refine_max_iterations);
}

void read_sun(TomlFields& f, PipelineConfig& c) {
  f.read("refraction", c.refraction);
  f.read("pressure_hpa", c.pressure_hpa);
  f.read("temperature_c", c.temperature_c);
  f.read("delta_t_s", c.delta_t_s);
}

void read_pan_tilt(TomlFields& f, PipelineConfig& c) {
  f.read("pan_offset_deg", c.pan_offset_deg);
  f.read("tilt_offset_deg", c.tilt_offset_deg);
  f.read("pan_axis_tilt_east_deg", c.pan_axis_tilt_east_deg);
  f.read("pan_axis_tilt_north_deg", c.pan_axis_tilt_north_deg);
  f.read("tilt_axis_yaw_deg", c.tilt_axis_yaw_deg);
  f.read("tilt_axis_roll_deg", c.tilt_axis_roll_deg);
  f.read("north_offset_deg", c.north_offset_deg);
}

struct Section {
  const char* name;
  void (*read)(TomlFields&, PipelineConfig&);
};
constexpr Section kSections[] = {{"response", read_response}, {"disparity", read_disparity},
                                 {"normals", read_normals},   {"vsky", read_vsky},
                                 {"shadow", read_shadow},     {"estimate", read_estimate},
                                 {"sun", read_sun},           {"pan_tilt", read_pan_tilt}};

// The preset named by `preset` (default balanced), an unknown name failing at its line.
PipelineConfig preset_of(TomlFields& top) {
  std::string preset = "balanced";
  top.read("preset", preset);
  try {
    return preset_config(preset);
  } catch (const std::invalid_argument& e) {
    top.fail("preset", e.what());
  }
}

// validate(), naming the line of the knob that is out of range (its messages
// start with the knob's key).
void validate_at_lines(const PipelineConfig& c, const toml::table& table, const std::string& file) {
  try {
    validate(c);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    const std::string key = what.substr(0, what.find(':'));
    const toml::node_view<const toml::node> at = table.at_path(key);
    const int line = static_cast<int>(at ? at.node()->source().begin.line : table.source().begin.line);
    throw InputError(file, line, "pipeline." + what);
  }
}

}  // namespace

PipelineConfig parse_pipeline_config(const toml::table& root, const std::string& file) {
  const toml::node* node = root.get("pipeline");
  if (!node) return preset_config("balanced");
  if (!node->is_table())
    throw InputError(file, static_cast<int>(node->source().begin.line), "pipeline: expected a table");
  const toml::table& table = *node->as_table();
  TomlFields top(table, file, "pipeline");
  PipelineConfig c = preset_of(top);
  top.read("threads", c.threads);
  for (const Section& s : kSections)
    if (const toml::table* t = top.subtable(s.name)) {
      TomlFields f(*t, file, std::string("pipeline.") + s.name);
      s.read(f, c);
      f.reject_unknown();
    }
  top.reject_unknown();
  validate_at_lines(c, table, file);
  return c;
}

}  // namespace probeless
