// The estimate stage: from verified dynamic-shadow samples to the sun and sky
// irradiance per RGB channel (docs/estimator.md has the derivations).
//
// Per sample and channel the ratio of the shadowed to the lit pixel fixes the
// sun-over-sky ratio k = E_sun_perp / E_sky_up; with gathered indirect light G
// each sample gives a line in (S, U) = c * (E_sky_up, E_sun_perp) instead.
// Samples vote in a Hough accumulator over log k (and log S when G is known),
// the strongest peak is refined with Ceres under a robust loss, the light model
// is chosen by BIC and the absolute level is tied to the camera's exposure.
//
// Units: "camera units" -- a white Lambertian surface with irradiance E shows
// the linear pixel value E / pi. Frames: world = ENU, camera = OpenCV.
#pragma once

#include "probeless/illumination.hpp"
#include "probeless/time.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

namespace probeless {

// Every knob of the estimator. Defaults are the "balanced" choice.
struct EstimatorConfig {
  // --- accumulator (Hough vote) ---
  int ratio_bins = 256;  // bins along log k over [k_min, k_max]
  double k_min = 0.02;   // smallest sun/sky ratio voted for
  double k_max = 200.0;  // largest
  int line_k_bins = 96;  // 2-D vote (with indirect light): bins along log k
  int line_s_bins = 96;  // 2-D vote: bins along log S (S relative to the exposure level)
  double s_min = 1e-2;   // S range of the 2-D vote, in units of the exposure level
  double s_max = 1e3;
  int max_votes = 4000;       // vote subsampling: at most this many samples per frame vote
  int max_line_votes = 300;   // of which at most this many draw their curve into the 2-D vote
  int max_candidates = 2000;  // kept samples of the window judged per frame (inliers, support, BIC)
  // --- sample screening ---
  double min_cos_sun = 0.05;  // n.s below this: grazing, the sun term is unreliable
  double min_vsky = 0.02;     // V_sky below this: the sky term is unreliable
  double min_linear = 1e-4;   // pixel values at or below: black (no ratio)
  double max_linear = 0.98;   // pixel values at or above: saturated
  double min_ratio = 1e-3;    // r = P_shadow / P_sun outside (min, max): not a usable shadow
  double max_ratio = 0.995;
  // --- robust refinement ---
  bool robust_refinement = true;  // Ceres refinement of the peak; off = peak (and median level) only
  double loss_scale = 0.05;       // Cauchy scale on the log-ratio residual (about 5 % noise)
  double inlier_log_tol = 0.12;   // |log r_obs - log r_pred| on every channel: inlier of the peak
  // The inlier tolerance widens to `inlier_spread_factor` x the data's own spread
  // around the peak (a broad peak of a noisy but clear sun), up to this.
  double max_inlier_log_tol = 0.35;
  double inlier_spread_factor = 2.5;
  int refine_max_samples = 250;  // the solver sees at most this many inliers (deterministic stride)
  // Levenberg-Marquardt steps per fit at most. The re-weighted iteration
  // converges linearly (about 0.76 a step on the recordings), so at 20 most
  // fits stop here rather than at the tolerance; docs/estimator.md, "Speed",
  // gives the measured effect of fits run to the tolerance (300 steps).
  int refine_max_iterations = 20;
  int keep_per_frame = 400;  // samples kept per frame for refinement over the window
  // Samples within a cell of this many pixels share their errors (stereo V_sky
  // and normals are smooth over a block, and a pixel keeps its error from frame
  // to frame): the uncertainty of k counts cells, not samples (cluster-robust).
  int correlation_px = 16;
  // --- temporal ---
  double forgetting_s = 0.5;  // evidence weight exp(-age / forgetting_s)
  double window_s = 2.0;      // evidence older than this is dropped
  double hold_max_s = 60.0;   // a stale estimate is held this long, then SkyOnly
  // Kalman filter on log k over frames (ratio_filter.hpp): random-walk drift
  // per sqrt(s), and the innovation (in sigmas) beyond which a change is
  // followed at once instead of averaged away.
  bool filter_ratio = true;
  double filter_drift_per_sqrt_s = 0.01;
  double filter_change_sigmas = 3.0;
  // --- model selection ---
  bool allow_gradient_sky = true;
  // std of the sky moment per V below this: the gradient's regressor does not
  // vary, g is not identifiable and is not fitted (otherwise the BIC decides).
  double min_moment_spread = 0.01;
  // std over the shadow samples of the sky the moving occluder hides from
  // them below this: the circumsolar excess h is not identifiable apart from k
  // and is not fitted.
  double min_hidden_sky_spread = 0.005;
  // The sky model changes when the other one's BIC (samples counted as image
  // cells) is better by more than bic_margin in model_switch_frames
  // consecutive frames (2: "positive" evidence on the BIC scale).
  double bic_margin = 2.0;
  int model_switch_frames = 2;
  int min_inliers = 15;       // fewer supporting samples: no consistent shadow evidence
  double min_support = 0.15;  // inliers / votes below this: no consistent evidence
  // --- the sun test ---
  // A sun is published only when the luminance-weighted k = E_sun_perp / E_sky_up
  // is above min_sun_ratio by sun_test_sigmas of its uncertainty; when it is
  // below by as much, the shadows are too faint for a sun (the moving object's
  // own occlusion of an overcast sky) and there is none; in between: unknown.
  double min_sun_ratio = 0.5;
  double sun_test_sigmas = 2.0;
  // --- absolute level ---
  bool use_indirect = true;  // use G when at least half the samples carry it
  // G is unreliable for a frame (fall back to the ratio vote) when at the line
  // solution the median share of the shadowed irradiance it claims exceeds this,
  double max_indirect_share = 0.6;
  // or when the lines' fit keeps less than this fraction of the ratio vote's support,
  double min_line_support_ratio = 0.5;
  // or the albedo it implies for the lit pixels (median) lies outside this range.
  double min_implied_albedo = 0.02;
  double max_implied_albedo = 1.0;
  // When the lines' own level is doubtful, G is still used, at a fixed level
  // set by an albedo: dropping G altogether biases k low by the whole
  // interreflected share (-38 % in red on courtyard-demo). The albedo is the
  // geometric mean of albedo_prior and the scene's median lit albedo as the
  // last trusted line fit implied it, when that is at most this old (s), else
  // albedo_prior. The mean hedges: on courtyard-demo the stereo pipeline's
  // trusted lines imply 0.64 and do well with it (k 4 / 6 / 7 %), on truth
  // geometry they imply 0.73 and over-correct (+45 %); the mean gives
  // 8 / 6 / 5 % and 11 / 14 / 16 %. Holding the trusted per-channel level
  // itself was worse (one bad channel persists).
  double scene_albedo_hold_s = 120.0;
  // The relative 1-sigma of the interreflection correction: the gathered G
  // sees only the surfaces in view, and its level relative to the sky rests
  // on an albedo; k's published uncertainty includes this share of how far G
  // moved log k. Measured on the public scenes: where G is used, k's error is
  // at most a fifth of G's correction (bright-horizon 5-7 % for a correction
  // of 20-46 %, wet-glossy-square 2-8 % for 20-50 %).
  double indirect_rel_sigma = 0.2;
  // The relative 1-sigma of the stereo V_sky's error shared by all samples:
  // k is proportional to V (k = V (1 - r) / (r n.s)), so a V error common to
  // the shadowed pixels moves k as much, in every frame alike, and the ratios
  // cannot reveal it (the cluster-robust sigma sees only what varies between
  // cells). vsky_mae is 0.07-0.16 on the public scenes; courtyard-demo's V
  // excess puts k +10 % high. Added to the published sigma of log k, not
  // averaged by the temporal filter.
  double vsky_rel_sigma = 0.08;
  double albedo_prior = 0.25;  // prior albedo of the lit surfaces (level = median lit / albedo)
  // The relative 1-sigma (in log) of albedo_prior as the albedo of a scene's
  // ground: worn asphalt ~0.1, concrete and grass 0.25-0.3, sand 0.4, so the
  // prior is known to a factor 1.5 (+-2 sigma: 0.11-0.56; the public scenes'
  // shadowed ground measures 0.19-0.37 against their truth). Where G is held
  // at an albedo's level, k moves with that albedo (G's share of the shadowed
  // light scales with it); the published sigma of log k allows for it
  // (docs/estimator.md, "Indirect light").
  double albedo_log_sigma = 0.405;
  double level_prior_sigma = 3.0;  // with G: sigma of log S around the albedo-prior level
  double sky_only_vsky = 0.8;      // SkyOnly level from the frame median: typical V_sky
  bool white_balance = true;       // the paper's normalisation: a white up-facing surface is grey
  // SH below the horizon: radiance = albedo * E_up / pi. The albedo is measured
  // on the visible up-facing ground (ExposureInput::ground_mean) when
  // ground_from_image and some ground is in view; else ground_albedo.
  bool ground_from_image = true;
  double ground_albedo = 0.2;

  // Every knob equal: a reload that changes none keeps the evidence.
  bool operator==(const EstimatorConfig&) const = default;
};

// The sun as the sun stage computed it, and the camera's attitude.
struct SunInput {
  cv::Vec3d direction_enu{0, 0, 1};  // unit, towards the sun
  bool above_horizon = false;
  double azimuth_deg = 0;    // from north, clockwise
  double elevation_deg = 0;  // apparent
  cv::Matx33d R_world_from_camera = cv::Matx33d::eye();
};

// The camera's current exposure, so the published level follows auto-gain.
struct ExposureInput {
  // A scalar proportional to the camera's current exposure: e.g. the median
  // luminance of the frame's usable linear pixels, or the relative exposure
  // from camera metadata. NaN or <= 0: unknown, taken as 1 (fixed exposure).
  double level = NAN;
  // The camera's relative exposure from its metadata (relative_exposure() of
  // the frame's exposure time and gain; include/probeless/frame.hpp), when the
  // frame carries both. Set and positive, it is the level in place of `level`:
  // an image's own median moves with the light as well as with the camera's
  // gain, the camera's values only with the gain.
  std::optional<double> camera_exposure;
  // Median linear RGB of the frame's usable pixels: the level of a SkyOnly
  // estimate when there are no shadow samples. NaN = unknown.
  cv::Vec3d frame_median{NAN, NAN, NAN};
  // Mean linear RGB of the visible up-facing ground (usable pixels whose
  // normal is within 30 deg of up): what a Lambertian ground sends upwards, in
  // camera units. NaN = no ground in view.
  cv::Vec3d ground_mean{NAN, NAN, NAN};
};

// What the shadow stage saw in the frame, beyond its samples: whether the frame
// could be compared at all and whether something moved through the view. A
// moving object that casts no consistent shadow under a sun above the horizon
// is evidence of no sun; a frame without either is no evidence either way.
struct ShadowEvidence {
  bool compared = false;       // a 0.5 s reference frame existed
  bool moving_object = false;  // a moving object was in view
};

class IlluminationEstimator {
 public:
  explicit IlluminationEstimator(EstimatorConfig config = {});
  ~IlluminationEstimator();
  IlluminationEstimator(IlluminationEstimator&&) noexcept;
  IlluminationEstimator& operator=(IlluminationEstimator&&) noexcept;

  // One frame: adds the frame's samples to the evidence and returns the
  // estimate. Never throws for bad sample content (NaN, Inf, zero normals are
  // screened out and counted); throws std::invalid_argument for an invalid config.
  Illumination update(TimePoint t, std::int64_t frame_index, const std::vector<ShadowSample>& samples,
                      const SunInput& sun, const ExposureInput& exposure,
                      const ShadowEvidence& evidence = {});

  // Forgets all evidence and the held estimate.
  void reset();
  const EstimatorConfig& config() const;
  void set_config(const EstimatorConfig& config);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Throws std::invalid_argument naming the first bad knob.
void validate(const EstimatorConfig& config);

// Shadow intensity as published: the fraction of an up-facing surface's
// irradiance that the sun provides, luminance-weighted (Rec. 709 weights):
// Y(s_z U) / Y(E_sky_up + s_z U) with s_z clamped to >= 0.
double shadow_intensity(const Rgb& sky_irradiance, const Rgb& sun_irradiance, const cv::Vec3d& sun_enu);

// ---------------------------------------------------------------------------
// Metrics for `probeless eval` (src/estimate/estimate_metrics.cpp).

// The true light of one frame.
struct TruthLight {
  bool sun_present = true;
  cv::Vec3d sun_direction_enu{0, 0, 1};
  Rgb sun_irradiance{};        // E_sun_perp
  Rgb sky_irradiance{};        // E_sky_up
  double exposure_factor = 1;  // the frame's exposure factor g(t)
};

// Fraction of frames whose sun presence matches the truth: Present where the
// truth has a sun, Absent where it has none; Unknown and frames without an
// estimate count as wrong. NaN for no frames.
double sun_present_accuracy(const std::vector<Illumination>& est, const std::vector<TruthLight>& truth);
// Median over frames where both the estimate and the truth have a sun of
// |k_est - k_true| / k_true, per channel. NaN when there are no such frames.
Rgb ratio_rel_err_rgb(const std::vector<Illumination>& est, const std::vector<TruthLight>& truth);
// The 90th percentile over the same frames of the worst channel's
// |k_est - k_true| / k_true: how far one frame's estimate can be off.
double ratio_p90_rel_err(const std::vector<Illumination>& est, const std::vector<TruthLight>& truth);
// Fraction of the same frames whose truth lies within +-n_sigma published
// ratio_uncertainty of the estimate in every channel (calibration of the
// uncertainty). NaN when there are no such frames.
double ratio_uncertainty_coverage(const std::vector<Illumination>& est, const std::vector<TruthLight>& truth,
                                  double n_sigma = 2.0);
// Sharpness of the uncertainty: the median over the same frames and their
// channels of |k_est - k_true| / ratio_uncertainty. A calibrated Gaussian
// 1-sigma gives 0.67; far below it, the uncertainty is wider than the error
// (coverage met by inflation); far above, narrower. NaN for no frames.
double ratio_error_over_sigma_median(const std::vector<Illumination>& est,
                                     const std::vector<TruthLight>& truth);
// Spearman rank correlation over the same frames between the published
// confidence and the worst channel's |k_est - k_true| / k_true: negative when
// a higher confidence goes with a smaller error. NaN for fewer than 3 frames
// or when either is constant.
double confidence_error_correlation(const std::vector<Illumination>& est,
                                    const std::vector<TruthLight>& truth);
// The lowest published confidence over the same frames (NaN for none).
double sun_confidence_min(const std::vector<Illumination>& est, const std::vector<TruthLight>& truth);
// Median angle (degrees) between the estimated and true sky (sun) RGB, both
// white-balanced by E_sky_up + max(0, s_z) E_sun_perp of their own illumination.
double sky_color_err_deg(const std::vector<Illumination>& est, const std::vector<TruthLight>& truth);
double sun_color_err_deg(const std::vector<Illumination>& est, const std::vector<TruthLight>& truth);
// Median over valid frames of |(level(t)/level(t0)) / (g(t) L(t) / (g(t0) L(t0))) - 1|,
// with level = luminance of E_sky_up + max(0, s_z) E_sun_perp, L the same of
// the truth's light (a cloud changes it), and t0 the first valid frame of the
// same light model.
double level_tracking_rel_err(const std::vector<Illumination>& est, const std::vector<TruthLight>& truth);
// Median angle (degrees) between estimated and true sun directions (sun frames).
double sun_direction_err_deg(const std::vector<Illumination>& est, const std::vector<TruthLight>& truth);

}  // namespace probeless
