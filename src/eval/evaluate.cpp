// evaluate_recording: the pipeline over a recording, scored against truth-v1.
#include "eval/stats.hpp"
#include "probeless/eval.hpp"

#include "probeless/estimate.hpp"
#include "probeless/geometry.hpp"
#include "probeless/pipeline.hpp"
#include "probeless/pipeline_runner.hpp"
#include "probeless/recording.hpp"
#include "probeless/shadow.hpp"
#include "probeless/truth.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace probeless {

namespace {

nlohmann::json rgb_or_null(const Rgb& v) {
  if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) return nullptr;
  return nlohmann::json::array({v[0], v[1], v[2]});
}

// What the frames of one run produced, collected for scoring.
struct Collected {
  std::vector<Illumination> estimates;
  std::vector<TruthLight> truths;
  std::vector<double> frame_ms, bad2, density, normal_err, verified_fraction;
  ShadowMaskAccumulator shadow_scores;
  bool scored_shadow = false;
  double vsky_err = NAN;  // the static scene's V_sky after the last frame
};

TruthLight truth_light_of(const Truth& truth, std::size_t i) {
  TruthLight tl;
  tl.sun_present = truth.sun_present;
  tl.sun_direction_enu = truth.sun_direction_enu;
  const TruthFrameLight light = truth.light(i);
  tl.sun_irradiance = light.E_sun_perp;
  for (std::size_t c = 0; c < 3; ++c)
    tl.sky_irradiance[c] = light.ratio_sun_over_sky[c] > 0 ? light.E_sun_perp[c] / light.ratio_sun_over_sky[c]
                                                           : truth.E_sky_horizontal[c];
  if (!truth.sun_present) tl.sky_irradiance = truth.E_sky_horizontal;
  tl.exposure_factor = truth.exposure(i);
  return tl;
}

void score_geometry(const Truth& truth, const Rig& rig, const FrameGeometry& g, std::size_t i, Collected& c) {
  const cv::Mat depth_truth = truth_depth_m(truth, i);
  if (depth_truth.empty()) return;
  const DisparityScore ds =
      disparity_bad_pct_and_density(g.disparity, depth_truth, rig.camera.fx, rig.camera.baseline_m);
  c.bad2.push_back(ds.bad_pct);
  c.density.push_back(ds.density);
  const cv::Mat n_truth = truth_normals(truth, i);
  if (!n_truth.empty()) c.normal_err.push_back(normal_median_error_deg(g.normals_world, n_truth));
}

void score_shadows(const Truth& truth, const ShadowFrameResult& shadows, std::size_t i, Collected& c) {
  if (shadows.verified.empty()) return;
  c.verified_fraction.push_back(static_cast<double>(cv::countNonZero(shadows.verified)) /
                                static_cast<double>(shadows.verified.total()));
  const cv::Mat dyn = truth_mask(truth, "dynamic_shadow", i);
  if (!dyn.empty()) {
    // Pixels that showed the moving object at t - lag were not a lit static
    // surface then: they are not scored (truth-v1 dynamic_shadow includes them).
    cv::Mat exclude;
    if (i >= static_cast<std::size_t>(truth.diff_lag_frames))
      exclude = truth_mask(truth, "occluder", i - static_cast<std::size_t>(truth.diff_lag_frames));
    c.shadow_scores.add(shadows.verified, dyn, exclude, shadows.classification);
    c.scored_shadow = true;
  }
  if (truth.has_wet) {
    const cv::Mat wet = truth_mask(truth, "wet", i);
    if (!wet.empty()) c.shadow_scores.add_wet(shadows.verified, wet);
  }
}

Collected run_and_collect(const RecordingReader& reader, const Truth& truth, const EvalOptions& options) {
  const Rig& rig = reader.rig();
  Pipeline pipeline(rig, options.pipeline);
  Collected c;
  std::size_t next = 0;
  auto read_next = [&]() -> std::optional<Frame> {
    if (next >= reader.size()) return std::nullopt;
    return reader.load(next++);
  };
  // Frames are read in order and none is skipped, so the i-th report is frame i's.
  std::size_t i = 0;
  run_frames(pipeline, read_next, [&](RunReport run) {
    c.frame_ms.push_back(run.report.timings_ms.count("total") ? run.report.timings_ms.at("total") : NAN);
    c.estimates.push_back(run.report.illumination);
    if (options.on_report) options.on_report(run);
    c.truths.push_back(truth_light_of(truth, i));
    if (options.geometry_every > 0 && i % static_cast<std::size_t>(options.geometry_every) == 0)
      score_geometry(truth, rig, pipeline.last_geometry(), i, c);
    score_shadows(truth, pipeline.last_shadows(), i, c);
    ++i;
    if (options.progress) options.progress(i, reader.size());
  });
  const cv::Mat vsky_truth = truth_vsky(truth);
  if (!vsky_truth.empty() && !pipeline.last_geometry().vsky.empty())
    c.vsky_err = vsky_mae(pipeline.last_geometry().vsky, vsky_truth);
  return c;
}

nlohmann::json shadow_keys(const Truth& truth, const Collected& c) {
  nlohmann::json out;
  const ShadowMaskScores& s = c.shadow_scores.scores();
  out["shadow_precision"] = c.scored_shadow ? number_or_null(s.precision()) : nullptr;
  out["shadow_recall"] = c.scored_shadow ? number_or_null(s.recall()) : nullptr;
  out["shadow_missed_by_class"] = nullptr;
  if (c.scored_shadow) {
    // Where the missed truth shadow went: the detector's class for each pixel.
    nlohmann::json missed = nlohmann::json::object();
    for (std::size_t k = 0; k < s.missed_by_class.size(); ++k)
      if (s.missed_by_class[k] > 0)
        missed[to_string(static_cast<ShadowPixelClass>(k))] = s.missed_by_class[k];
    out["shadow_missed_by_class"] = missed;
  }
  out["wet_false_positive_rate"] = truth.has_wet ? number_or_null(s.wet_false_positive_rate()) : nullptr;
  // Mean over compared frames: on a scene without sun it is all false.
  double sum = 0;
  for (double v : c.verified_fraction) sum += v;
  out["verified_pixel_fraction"] = c.verified_fraction.empty()
                                       ? nlohmann::json(nullptr)
                                       : nlohmann::json(sum / c.verified_fraction.size());
  return out;
}

// Fraction of the sun-model estimates that chose the gradient sky.
double gradient_sky_fraction(const std::vector<Illumination>& est) {
  std::size_t sun = 0, gradient = 0;
  for (const Illumination& e : est) {
    if (!is_sun_model(e.model)) continue;
    ++sun;
    gradient += e.model == LightModel::SunGradientSky ? 1 : 0;
  }
  return sun == 0 ? NAN : static_cast<double>(gradient) / static_cast<double>(sun);
}

nlohmann::json light_keys(const Truth& truth, const Collected& c) {
  // Frames before the lag have no evidence; score the estimate where one exists.
  std::vector<Illumination> est;
  std::vector<TruthLight> tru;
  for (std::size_t i = 0; i < c.estimates.size(); ++i)
    if (c.estimates[i].valid) est.push_back(c.estimates[i]), tru.push_back(c.truths[i]);
  // The sun decision from the first frame that has a 0.5 s predecessor on.
  const auto lag = std::min(c.estimates.size(), static_cast<std::size_t>(std::max(0, truth.diff_lag_frames)));
  const std::vector<Illumination> decided(c.estimates.begin() + static_cast<std::ptrdiff_t>(lag),
                                          c.estimates.end());
  const std::vector<TruthLight> decided_truth(c.truths.begin() + static_cast<std::ptrdiff_t>(lag),
                                              c.truths.end());
  nlohmann::json out;
  out["estimated_frames"] = est.size();
  out["sun_present_accuracy"] = number_or_null(sun_present_accuracy(decided, decided_truth));
  out["ratio_rel_err_rgb"] = rgb_or_null(ratio_rel_err_rgb(est, tru));
  out["ratio_p90_rel_err"] = number_or_null(ratio_p90_rel_err(est, tru));
  out["ratio_coverage_2sigma"] = number_or_null(ratio_uncertainty_coverage(est, tru, 2.0));
  out["ratio_error_over_sigma_median"] = number_or_null(ratio_error_over_sigma_median(est, tru));
  out["confidence_error_correlation"] = number_or_null(confidence_error_correlation(est, tru));
  out["sun_confidence_min"] = number_or_null(sun_confidence_min(est, tru));
  out["gradient_sky_fraction"] = number_or_null(gradient_sky_fraction(est));
  out["sky_color_err_deg"] = number_or_null(sky_color_err_deg(est, tru));
  out["sun_color_err_deg"] = number_or_null(sun_color_err_deg(est, tru));
  const bool exposure_varies = std::any_of(truth.exposure_factor.begin(), truth.exposure_factor.end(),
                                           [](double f) { return std::abs(f - 1.0) > 1e-9; });
  out["level_tracking_rel_err"] =
      exposure_varies ? number_or_null(level_tracking_rel_err(est, tru)) : nullptr;
  out["sun_direction_err_deg"] = number_or_null(sun_direction_err_deg(c.estimates, c.truths));
  return out;
}

}  // namespace

nlohmann::json evaluate_recording(const std::filesystem::path& dir, const EvalOptions& options) {
  const RecordingReader reader(dir);
  if (!has_truth(dir))
    throw InputError((dir / "truth.json").string(), 0, "missing: eval needs a recording with truth");
  const Truth truth = read_truth(dir);
  const Collected c = run_and_collect(reader, truth, options);

  nlohmann::json out;
  out["recording"] = std::filesystem::path(dir).lexically_normal().filename().string();
  if (out["recording"].get<std::string>().empty())
    out["recording"] = std::filesystem::path(dir).lexically_normal().parent_path().filename().string();
  out["preset"] = options.pipeline.preset;
  out["frames"] = reader.size();
  out["ms_per_frame_median"] = number_or_null(median_of_finite(c.frame_ms));
  out["disparity_bad2_pct"] = number_or_null(median_of_finite(c.bad2));
  out["disparity_density"] = number_or_null(median_of_finite(c.density));
  out["normal_median_err_deg"] = number_or_null(median_of_finite(c.normal_err));
  out["vsky_mae"] = number_or_null(c.vsky_err);
  out.update(shadow_keys(truth, c));
  out.update(light_keys(truth, c));
  return out;
}

}  // namespace probeless
