// evaluate_recording: the pipeline over a recording, scored against truth-v1.
#include "eval/stats.hpp"
#include "probeless/eval.hpp"

#include "probeless/estimate.hpp"
#include "probeless/geometry.hpp"
#include "probeless/pipeline.hpp"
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

}  // namespace

nlohmann::json evaluate_recording(const std::filesystem::path& dir, const EvalOptions& options) {
  const RecordingReader reader(dir);
  if (!has_truth(dir))
    throw InputError((dir / "truth.json").string(), 0, "missing: eval needs a recording with truth");
  const Truth truth = read_truth(dir);
  const Rig& rig = reader.rig();
  Pipeline pipeline(rig, options.pipeline);

  std::vector<Illumination> estimates;
  std::vector<TruthLight> truths;
  std::vector<double> frame_ms, bad2, density, normal_err;
  ShadowMaskAccumulator shadow_scores;
  bool scored_shadow = false;

  for (std::size_t i = 0; i < reader.size(); ++i) {
    const Frame frame = reader.load(i);
    const auto start = std::chrono::steady_clock::now();
    const FrameReport report = pipeline.process(frame);
    frame_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    estimates.push_back(report.illumination);
    if (options.on_report) options.on_report(report);

    TruthLight tl;
    tl.sun_present = truth.sun_present;
    tl.sun_direction_enu = truth.sun_direction_enu;
    const TruthFrameLight light = truth.light(i);
    tl.sun_irradiance = light.E_sun_perp;
    for (int c = 0; c < 3; ++c)
      tl.sky_irradiance[static_cast<std::size_t>(c)] =
          light.ratio_sun_over_sky[static_cast<std::size_t>(c)] > 0
              ? light.E_sun_perp[static_cast<std::size_t>(c)] /
                    light.ratio_sun_over_sky[static_cast<std::size_t>(c)]
              : truth.E_sky_horizontal[static_cast<std::size_t>(c)];
    if (!truth.sun_present) tl.sky_irradiance = truth.E_sky_horizontal;
    tl.exposure_factor = truth.exposure(i);
    truths.push_back(tl);

    const FrameGeometry& g = pipeline.last_geometry();
    const cv::Mat depth_truth = truth_depth_m(truth, i);
    if (!depth_truth.empty() && options.geometry_every > 0 &&
        i % static_cast<std::size_t>(options.geometry_every) == 0) {
      const DisparityScore ds =
          disparity_bad_pct_and_density(g.disparity, depth_truth, rig.camera.fx, rig.camera.baseline_m);
      bad2.push_back(ds.bad_pct);
      density.push_back(ds.density);
      const cv::Mat n_truth = truth_normals(truth, i);
      if (!n_truth.empty()) normal_err.push_back(normal_median_error_deg(g.normals_world, n_truth));
    }
    const cv::Mat dyn = truth_mask(truth, "dynamic_shadow", i);
    const ShadowFrameResult& shadows = pipeline.last_shadows();
    if (!dyn.empty() && !shadows.verified.empty()) {
      // Pixels that showed the moving object at t - lag were not a lit static
      // surface then: they are not scored (truth-v1 dynamic_shadow includes them).
      cv::Mat exclude;
      if (i >= static_cast<std::size_t>(truth.diff_lag_frames))
        exclude = truth_mask(truth, "occluder", i - static_cast<std::size_t>(truth.diff_lag_frames));
      shadow_scores.add(shadows.verified, dyn, exclude, shadows.classification);
      scored_shadow = true;
    }
    if (truth.has_wet && !shadows.verified.empty()) {
      const cv::Mat wet = truth_mask(truth, "wet", i);
      if (!wet.empty()) shadow_scores.add_wet(shadows.verified, wet);
    }
    if (options.progress) options.progress(i + 1, reader.size());
  }

  double vsky_err = NAN;
  const cv::Mat vsky_truth = truth_vsky(truth);
  if (!vsky_truth.empty() && !pipeline.last_geometry().vsky.empty())
    vsky_err = vsky_mae(pipeline.last_geometry().vsky, vsky_truth);

  // Frames before the lag have no evidence; score the estimate where one exists.
  std::vector<Illumination> est_scored;
  std::vector<TruthLight> truth_scored;
  for (std::size_t i = 0; i < estimates.size(); ++i)
    if (estimates[i].valid) {
      est_scored.push_back(estimates[i]);
      truth_scored.push_back(truths[i]);
    }

  nlohmann::json out;
  out["recording"] = dir.filename().string();
  out["preset"] = options.pipeline.preset;
  out["frames"] = reader.size();
  out["estimated_frames"] = est_scored.size();
  out["ms_per_frame_median"] = number_or_null(median_of_finite(frame_ms));
  out["disparity_bad2_pct"] = number_or_null(median_of_finite(bad2));
  out["disparity_density"] = number_or_null(median_of_finite(density));
  out["normal_median_err_deg"] = number_or_null(median_of_finite(normal_err));
  out["vsky_mae"] = number_or_null(vsky_err);
  const ShadowMaskScores& s = shadow_scores.scores();
  out["shadow_precision"] = scored_shadow ? number_or_null(s.precision()) : nullptr;
  out["shadow_recall"] = scored_shadow ? number_or_null(s.recall()) : nullptr;
  if (scored_shadow) {
    // Where the missed truth shadow went: the detector's class for each pixel.
    static constexpr const char* kClassNames[] = {"unchanged", "moving",        "unusable", "brightened",
                                                  "grey",      "off_direction", "isolated", "verified",
                                                  "off_ratio", "penumbra"};
    static_assert(std::size(kClassNames) == kShadowPixelClassCount);
    nlohmann::json missed = nlohmann::json::object();
    for (std::size_t c = 0; c < s.missed_by_class.size(); ++c)
      if (s.missed_by_class[c] > 0) missed[kClassNames[c]] = s.missed_by_class[c];
    out["shadow_missed_by_class"] = missed;
  } else {
    out["shadow_missed_by_class"] = nullptr;
  }
  out["wet_false_positive_rate"] = truth.has_wet ? number_or_null(s.wet_false_positive_rate()) : nullptr;
  out["sun_present_accuracy"] = number_or_null(sun_present_accuracy(estimates, truths));
  out["ratio_rel_err_rgb"] = rgb_or_null(ratio_rel_err_rgb(est_scored, truth_scored));
  out["sky_color_err_deg"] = number_or_null(sky_color_err_deg(est_scored, truth_scored));
  out["sun_color_err_deg"] = number_or_null(sun_color_err_deg(est_scored, truth_scored));
  const bool exposure_varies = std::any_of(truth.exposure_factor.begin(), truth.exposure_factor.end(),
                                           [](double f) { return std::abs(f - 1.0) > 1e-9; });
  out["level_tracking_rel_err"] =
      exposure_varies ? number_or_null(level_tracking_rel_err(est_scored, truth_scored)) : nullptr;
  out["sun_direction_err_deg"] = number_or_null(sun_direction_err_deg(estimates, truths));
  return out;
}

}  // namespace probeless
