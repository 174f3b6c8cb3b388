// IlluminationEstimator: screening, temporal evidence, vote, refinement, model
// selection and level (the steps are documented in docs/estimator.md).
#include "attempt_choice.hpp"
#include "confidence.hpp"
#include "evidence.hpp"
#include "frame_context.hpp"
#include "frame_level.hpp"
#include "level.hpp"
#include "level_history.hpp"
#include "output.hpp"
#include "published_sigma.hpp"
#include "ratio_filter.hpp"
#include "screening.hpp"
#include "sky_fit.hpp"
#include "sun_presence.hpp"

#include <algorithm>
#include <numbers>
#include <numeric>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace probeless {

using namespace estimate_detail;

struct IlluminationEstimator::Impl {
  EstimatorConfig cfg;
  EvidenceWindow window;
  bool have_state = false;
  EstimateState state;
  // Per-frame work buffers, reused so a steady stream allocates little.
  std::vector<Sample> usable;
  std::vector<const Sample*> candidates;
  FrameBuffers buffers;
  PreviousFit last_fit;      // a warm start when the peak has not moved
  SceneAlbedo scene_albedo;  // from the last trusted line fit

  // The published level: a median over the recent sun estimates.
  LevelHistory level_history;

  explicit Impl(const EstimatorConfig& c) { configure(c); }
  void configure(const EstimatorConfig& c) {
    validate(c);
    cfg = c;
    window.configure(c);
    have_state = false;
    last_fit = {};
    scene_albedo = {};
    level_history.clear();
    presence_memory.clear();
    ratio_filter.reset();
    sky_choice.reset();
  }

  Illumination no_estimate(const std::string& why, const SunInput& sun, const cv::Vec3d& s, TimePoint t,
                           std::int64_t idx) {
    EstimateState none;
    none.reason = why;
    none.evidence_t = t;
    return make_illumination(none, sun, s, 1.0, t, idx, cfg);
  }

  // SkyOnly: grey (white-balanced) sky whose level comes from the frame median.
  // `decided`: the presence has been through presence_memory already.
  Illumination sky_only(std::string why, const SunInput& sun, const cv::Vec3d& s, const ExposureInput& ex,
                        double level, TimePoint t, std::int64_t idx, SunPresence presence,
                        bool decided = false) {
    EstimateState st;
    st.model = LightModel::SkyOnly;
    st.presence =
        decided ? presence : presence_memory.decide(presence, t, cfg.hold_max_s, sun_confirm_s(), why);
    if (st.presence == SunPresence::Absent) ratio_filter.reset();  // a sun that comes back is new
    st.reason = why;
    st.evidence_t = t;
    const cv::Vec3d& m = ex.frame_median;
    double median_y = NAN;
    if (std::isfinite(m[0]) && std::isfinite(m[1]) && std::isfinite(m[2]))
      median_y = luminance({m[0], m[1], m[2]});
    if (median_y > 0) {
      const double S = std::numbers::pi * median_y / (cfg.albedo_prior * cfg.sky_only_vsky) / level;
      st.sky_rel = {S, S, S};
      st.reason += "; level from the frame median and the albedo prior";
    } else if (have_state) {
      const double y = luminance(state.sky_rel);
      st.sky_rel = {y, y, y};
      st.reason += "; level held from the last estimate";
    } else {
      return no_estimate(why + "; no exposure level to set the sky's level", sun, s, t, idx);
    }
    st.confidence = sky_only_confidence(st.presence, median_y > 0);
    state = st;
    have_state = true;
    return make_illumination(st, sun, s, level, t, idx, cfg);
  }

  // How long a sun must persist to overturn a decided "no sun": 2 forgetting
  // times, after which e^-2 = 14 % of the window's weight is from before the
  // first frame that saw it (the confirmation rests on mostly new evidence).
  double sun_confirm_s() const { return 2 * cfg.forgetting_s; }
  double sun_z = 1;                // the sun direction's up component, this frame
  RatioFilter ratio_filter;        // log k over frames
  SkyModelChoice sky_choice;       // uniform or gradient sky, with hysteresis
  ShadowEvidence evidence;         // this frame's
  PresenceMemory presence_memory;  // keeps a decided "no sun" through undecided frames

  // Without a consistent sun in the evidence: there is none when something
  // moved through a compared frame and cast no consistent shadow; otherwise
  // the frame says nothing either way.
  static std::string presence_note(SunPresence p) {
    return p == SunPresence::Absent ? "; no sun: the moving object cast no consistent shadow"
                                    : "; sun unknown: nothing has moved through a compared frame yet";
  }
  Illumination no_sun(const std::string& why, const SunInput& sun, const cv::Vec3d& s,
                      const ExposureInput& ex, double level, TimePoint t, std::int64_t idx) {
    const SunPresence p = presence_without_sun(evidence);
    return sky_only(why + presence_note(p), sun, s, ex, level, t, idx, p);
  }

  Illumination update(TimePoint t, std::int64_t idx, const std::vector<ShadowSample>& in, const SunInput& sun,
                      const ExposureInput& ex, const ShadowEvidence& ev) {
    evidence = ev;
    cv::Vec3d s = sun.direction_enu;
    const double sn = cv::norm(s);
    const bool s_ok = std::isfinite(sn) && sn > 0.5 && sn < 1.5;
    if (s_ok) s /= sn;
    sun_z = s_ok ? s[2] : 1.0;
    const double level = exposure_level(ex);  // the camera's metadata when it has some
    if (!s_ok)
      return no_estimate("no estimate: the sun direction is not a unit vector", sun, {0, 0, 1}, t, idx);
    if (!sun.above_horizon || s[2] <= 0) {
      window.clear();  // shadows of a sun below the horizon are not evidence
      return sky_only("SkyOnly: the sun is below the horizon", sun, s, ex, level, t, idx,
                      SunPresence::Absent);
    }

    // 1. Screen this frame's samples (a stride of at most max_votes of them).
    const ScreenCounts counts = screen_samples(in, s, level, cfg, usable);

    // 2. Forget old evidence; add this frame's votes.
    window.advance(t);
    window.add(t, usable);

    if (counts.used == 0) {
      // No new evidence: hold the last sun estimate, stale, or fall back to SkyOnly.
      const std::string why = counts.total == 0 ? "no shadow samples" : counts.describe();
      if (auto held = held_sun(why, sun, s, level, t, idx)) return *held;
      return no_sun("SkyOnly: no consistent shadow evidence (" + why + ")", sun, s, ex, level, t, idx);
    }
    return estimate(t, idx, sun, s, ex, level);
  }

  // The last sun estimate, stale, while it is at most hold_max_s old; else nothing.
  std::optional<Illumination> held_sun(const std::string& why, const SunInput& sun, const cv::Vec3d& s,
                                       double level, TimePoint t, std::int64_t idx) const {
    if (!have_state || !is_sun_model(state.model) || seconds_between(state.evidence_t, t) > cfg.hold_max_s)
      return std::nullopt;
    Illumination held = make_illumination(state, sun, s, level, t, idx, cfg);
    held.stale = true;
    held.reason = state.reason + " [stale: " + why + "]";
    return held;
  }

  // Steps 3-8: the window's evidence, the chosen attempt, the sky model, the
  // filtered k and the level; step 9 (publish_sun) tests and publishes it.
  Illumination estimate(TimePoint t, std::int64_t idx, const SunInput& sun, const cv::Vec3d& s,
                        const ExposureInput& ex, double level) {
    // 3. The window's evidence; the ratio vote always, the line vote when G is carried.
    window.candidates(t, candidates);
    buffers.residuals.clear();  // the residuals are of this frame's candidates
    const std::int64_t votes = window.votes();
    const bool have_lines = cfg.use_indirect && window.line_votes() > 0 && window.line_votes() * 2 >= votes;
    // Samples of one image cell share their errors: the BICs count cells.
    const FrameContext ctx{cfg, window,   candidates, cell_fraction(candidates), t, sun_z,
                           ex,  last_fit, buffers};

    // 4-6. Peak, inliers and uniform fit; G is used unless it looks unreliable.
    AttemptChoice choice = choose_attempt(ctx, have_lines, scene_albedo);
    Attempt& chosen = choice.chosen;
    if (!chosen.ok) {
      Illumination out = no_sun("SkyOnly: no consistent shadow evidence (" + chosen.why + ")" + choice.note,
                                sun, s, ex, level, t, idx);
      out.votes = votes;
      out.inliers = inlier_count(chosen.inliers.size(), votes);
      return out;
    }

    // 7. Model selection by BIC (samples counted as cells), with hysteresis.
    SkyFit sky = choose_sky(ctx, chosen, sky_choice);
    if (!sky.sun) return sky_only(sky.why + choice.note, sun, s, ex, level, t, idx, SunPresence::Absent);
    if (sky.model == LightModel::SunGradientSky)
      chosen.inliers = inliers_of(ctx, sky.best.params, sky.model, chosen.tol);
    last_fit.have = true;
    last_fit.params = sky.best.params;
    // The fits' mixture mean (choose_attempt); the warm start keeps the chosen fit's own k.
    for (int c = 0; c < 3; ++c) sky.best.params.log_k[c] += choice.log_k_shift[c];
    std::string why = sky.why;

    // 7b. Temporal filter; the systematic terms of the sky model and of G.
    std::array<double, 3> systematic_var{};
    for (int c = 0; c < 3; ++c) systematic_var[c] = sky.model_var[c] + choice.indirect_var[c];
    const std::array<double, 3> sigma_log_k = filter_ratio(ctx, ratio_filter, sky.best, systematic_var, why);
    if (chosen.tol > cfg.inlier_log_tol) {
      std::ostringstream os;
      os.precision(4);
      os << "; inlier tolerance widened to the data's spread: " << chosen.tol;
      why += os.str();
    }

    // 8. Level: line intersection (with the albedo prior as its prior) or the albedo prior.
    EstimateState st;
    st.model = sky.model;
    st.gradient = sky.best.params.g;
    for (int c = 0; c < 3; ++c) st.k[c] = std::exp(sky.best.params.log_k[c]);
    std::array<double, 3> S{};
    const bool level_ok = level_of(ctx, chosen, sky, S, why);
    why += choice.note;
    if (!level_ok)
      return sky_only("SkyOnly: no usable level from the lit pixels", sun, s, ex, level, t, idx,
                      SunPresence::Unknown);
    const std::size_t level_estimates = level_history.smooth(t, cfg.window_s, s[2], st.k, S);
    if (level_estimates > 1)
      why += "; level: median of the last " + std::to_string(level_estimates) + " estimates";
    st.sky_rel = cfg.white_balance ? white_balanced(S, st.k, s[2]) : S;
    st.votes = votes;
    st.inliers = inlier_count(chosen.inliers.size(), votes);
    return publish_sun(st, choice, sigma_log_k, why, sun, s, ex, level, t, idx);
  }

  // Inliers among the judged samples (the candidates), scaled to all votes of the window.
  std::int64_t inlier_count(std::size_t n, std::int64_t votes) const {
    return static_cast<std::int64_t>(
        std::llround(static_cast<double>(n) * static_cast<double>(votes) /
                     static_cast<double>(std::max<std::size_t>(1, candidates.size()))));
  }

  // Step 9: the uncertainty, the sun test and the confidence; the fitted sun
  // is published only once the test (and presence_memory) says it is one.
  Illumination publish_sun(EstimateState& st, const AttemptChoice& choice,
                           const std::array<double, 3>& sigma_log_k, std::string& why, const SunInput& sun,
                           const cv::Vec3d& s, const ExposureInput& ex, double level, TimePoint t,
                           std::int64_t idx) {
    const Attempt& chosen = choice.chosen;
    for (int c = 0; c < 3; ++c) st.sigma_k[c] = st.k[c] * sigma_log_k[c];
    // A sun decided present stays so through frames whose test is undecided:
    // such a frame publishes its own fit (with its wide sigma), not an older one.
    const SunTest test = test_fitted_sun(st, cfg);
    if (test.presence == SunPresence::Unknown &&
        presence_memory.holds(SunPresence::Present, t, cfg.hold_max_s))
      why += "; " + test.why + ": a sun, as decided before";
    else if (test.presence != SunPresence::Present) {
      if (test.presence == SunPresence::Unknown)
        if (auto held = held_sun(test.why, sun, s, level, t, idx)) return *held;
      return sky_only("SkyOnly: " + test.why + " (" + why + ")", sun, s, ex, level, t, idx, test.presence);
    }
    std::string pending;
    if (presence_memory.decide(SunPresence::Present, t, cfg.hold_max_s, sun_confirm_s(), pending) !=
        SunPresence::Present)
      return sky_only("SkyOnly: " + why + pending, sun, s, ex, level, t, idx, SunPresence::Absent, true);
    // G's level: published, not tested (see AttemptChoice::level_var).
    for (int c = 0; c < 3; ++c)
      st.sigma_k[c] = st.k[c] * std::sqrt(sigma_log_k[c] * sigma_log_k[c] + choice.level_var[c]);
    st.confidence = estimate_confidence(chosen.support, distinct_cells(chosen.inliers), cfg.min_inliers,
                                        relative_sigma(st.k, st.sigma_k));
    st.reason = why;
    st.evidence_t = t;
    state = st;
    have_state = true;
    return make_illumination(st, sun, s, level, t, idx, cfg);
  }
};

IlluminationEstimator::IlluminationEstimator(EstimatorConfig config)
    : impl_(std::make_unique<Impl>(config)) {}
IlluminationEstimator::~IlluminationEstimator() = default;
IlluminationEstimator::IlluminationEstimator(IlluminationEstimator&&) noexcept = default;
IlluminationEstimator& IlluminationEstimator::operator=(IlluminationEstimator&&) noexcept = default;

Illumination IlluminationEstimator::update(TimePoint t, std::int64_t frame_index,
                                           const std::vector<ShadowSample>& samples, const SunInput& sun,
                                           const ExposureInput& exposure, const ShadowEvidence& evidence) {
  Illumination il = impl_->update(t, frame_index, samples, sun, exposure, evidence);
  if (il.valid && impl_->cfg.ground_from_image) {
    if (const auto albedo = estimate_detail::measured_ground_albedo(il, exposure.ground_mean))
      estimate_detail::set_environment_sh(il, *albedo);
  }
  return il;
}

void IlluminationEstimator::reset() { impl_->configure(impl_->cfg); }
const EstimatorConfig& IlluminationEstimator::config() const { return impl_->cfg; }
void IlluminationEstimator::set_config(const EstimatorConfig& config) { impl_->configure(config); }

}  // namespace probeless
