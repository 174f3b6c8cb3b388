// IlluminationEstimator: screening, temporal evidence, vote, refinement, model
// selection and level (the steps are documented in docs/estimator.md).
#include "confidence.hpp"
#include "evidence.hpp"
#include "level.hpp"
#include "level_bracket.hpp"
#include "level_history.hpp"
#include "output.hpp"
#include "ratio_filter.hpp"
#include "refine.hpp"
#include "screening.hpp"
#include "sky_model_choice.hpp"
#include "sun_presence.hpp"

#include <algorithm>
#include <numbers>
#include <numeric>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace probeless {

using namespace estimate_detail;

namespace {

// Every `stride`-th element so that at most `limit` remain, deterministic.
void stride_subsample(const std::vector<const Sample*>& v, int limit, std::vector<const Sample*>& out) {
  out.clear();
  if (static_cast<int>(v.size()) <= limit) {
    out = v;
    return;
  }
  const double step = static_cast<double>(v.size()) / limit;
  for (int i = 0; i < limit; ++i) out.push_back(v[static_cast<std::size_t>(i * step)]);
}

double weight_of(const std::vector<const Sample*>& v) {
  double w = 0;
  for (const Sample* x : v) w += x->weight;
  return w;
}

double moment_spread(const std::vector<const Sample*>& s) {
  // Spread of the gradient's regressor (M / V) over samples that carry a moment.
  double sum = 0, sum2 = 0, n = 0;
  for (const Sample* p : s)
    if (p->has_moment)
      for (double x : {p->m_shadow / p->v_shadow, p->m_lit / p->v_lit}) sum += x, sum2 += x * x, n += 1;
  if (n < 8) return 0;
  const double mean = sum / n;
  return std::sqrt(std::max(0.0, sum2 / n - mean * mean));
}

}  // namespace

// One way of explaining the window's evidence: the peak of one vote (the ratio
// vote ignoring G, or the line vote using it), its inliers and the refined
// uniform-sky fit.
struct Attempt {
  bool ok = false;
  bool lines = false;
  bool fixed_level = false;  // lines with log S held fixed (not fitted)
  std::string why;           // when !ok: why there is no consistent evidence
  ModelParams peak;
  double tol = 0;      // inlier tolerance used (adaptive, see spread_tolerance)
  double support = 0;  // weighted inliers / weighted candidates
  std::vector<const Sample*> inliers;
  FitResult uni;
};

struct IlluminationEstimator::Impl {
  EstimatorConfig cfg;
  EvidenceWindow window;
  bool have_state = false;
  EstimateState state;
  // Per-frame work buffers, reused so a steady stream allocates little.
  std::vector<Sample> usable;
  std::vector<const Sample*> candidates, fit_set;
  std::vector<double> spread_buf;
  // The last refined fit, a warm start when the peak has not moved.
  bool have_last = false;
  ModelParams last_fit;
  // Median lit albedo implied by the last trusted line fit (see albedo_for).
  bool have_scene_albedo = false;
  double scene_albedo = 0;
  TimePoint scene_albedo_t;

  // The published level: a median over the recent sun estimates.
  LevelHistory level_history;

  // The albedo that sets the level of G at a fixed level: the geometric mean
  // of the prior and the scene's, as the last trusted line fit measured it (at
  // most scene_albedo_hold_s old), else the configured prior.
  double albedo_for(TimePoint t) const {
    if (have_scene_albedo && std::isfinite(scene_albedo) && scene_albedo > 0 &&
        seconds_between(scene_albedo_t, t) <= cfg.scene_albedo_hold_s)
      return std::exp(0.5 * (std::log(scene_albedo) + std::log(cfg.albedo_prior)));
    return cfg.albedo_prior;
  }

  explicit Impl(const EstimatorConfig& c) { configure(c); }
  void configure(const EstimatorConfig& c) {
    validate(c);
    cfg = c;
    window.configure(c);
    have_state = false;
    have_last = false;
    have_scene_albedo = false;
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

  // The inlier tolerance: inlier_log_tol, widened to inlier_spread_factor x the
  // data's own spread around the peak (median worst-channel residual of the
  // candidates within twice the largest tolerance), at most max_inlier_log_tol.
  // A noisy but clear sun gives a broad peak whose samples all lie within a few
  // spreads; the fixed tolerance would call most of them outliers.
  double spread_tolerance(const ModelParams& p) {
    spread_buf.clear();
    const double wide = 2 * cfg.max_inlier_log_tol;
    const Predictor pred(p, LightModel::SunUniformSky);
    for (const Sample* x : candidates) {
      const double e = pred.worst(*x);
      if (e <= wide) spread_buf.push_back(e);
    }
    if (spread_buf.size() < static_cast<std::size_t>(cfg.min_inliers)) return cfg.inlier_log_tol;
    auto mid = spread_buf.begin() + static_cast<std::ptrdiff_t>(spread_buf.size() / 2);
    std::nth_element(spread_buf.begin(), mid, spread_buf.end());
    return std::clamp(cfg.inlier_spread_factor * *mid, cfg.inlier_log_tol, cfg.max_inlier_log_tol);
  }

  std::vector<const Sample*> inliers_of(const ModelParams& p, LightModel m, double tol) const {
    std::vector<const Sample*> out;
    out.reserve(candidates.size());
    const Predictor pred(p, m);
    for (const Sample* x : candidates)
      if (pred.worst(*x) <= tol) out.push_back(x);
    return out;
  }

  // Options for refining a fit around `around` over `inliers`, which are also
  // strided into fit_set (the refinement's samples). The level is free with
  // lines, held at `around`'s with a fixed level; a free level's prior is the
  // albedo-prior level of fit_set (around's own where that is undefined).
  FitOptions fit_options(const std::vector<const Sample*>& inliers, const ModelParams& around, bool lines,
                         bool fixed_level) {
    FitOptions fo;
    fo.robust = true;
    fo.loss_scale = cfg.loss_scale;
    fo.fit_level = lines && !fixed_level;
    fo.level_prior_sigma = cfg.level_prior_sigma;
    stride_subsample(inliers, cfg.refine_max_samples, fit_set);
    if (fixed_level) {
      fo.log_s_prior = around.log_s;
      return fo;
    }
    const auto prior = albedo_prior_level(fit_set, around, LightModel::SunUniformSky, cfg.albedo_prior);
    for (int c = 0; c < 3; ++c)
      fo.log_s_prior[c] = std::isfinite(prior[c]) ? std::log(prior[c]) : around.log_s[c];
    return fo;
  }

  // Peak, inliers and (with `refine`) the refined uniform fit of one vote.
  Attempt attempt(bool lines, bool refine = true) {
    Attempt a;
    a.lines = lines;
    a.peak.indirect = lines;
    const EvidenceWindow& w = window;
    for (int c = 0; c < 3; ++c) {
      const Peak p = lines ? find_peak_2d(w.lines().channel(c), w.line_k_axis(), w.line_s_axis())
                           : find_peak_1d(w.ratio().channel(c), w.k_axis());
      if (!p.found) {
        a.why = "no vote peak";
        return a;
      }
      a.peak.log_k[c] = std::log(p.k);
      a.peak.log_s[c] = lines ? std::log(p.s) : 0.0;
    }
    a.tol = spread_tolerance(a.peak);
    a.inliers = inliers_of(a.peak, LightModel::SunUniformSky, a.tol);
    a.support = weight_of(a.inliers) / std::max(1e-12, weight_of(candidates));
    if (static_cast<int>(a.inliers.size()) < cfg.min_inliers || a.support < cfg.min_support) {
      std::ostringstream os;
      os << a.inliers.size() << " of " << candidates.size() << " samples support the strongest peak";
      a.why = os.str();
      return a;
    }
    a.uni.params = a.peak;
    if (!lines) a.uni.params.log_s = {0, 0, 0};
    a.ok = true;
    if (refine) refine_attempt(a);
    return a;
  }

  // uncertainty = false: an intermediate fit whose sigma is never used.
  void refine_attempt(Attempt& a, bool uncertainty = true) {
    const bool lines = a.lines;
    FitOptions fo = fit_options(a.inliers, a.peak, lines, a.fixed_level);
    fo.uncertainty = uncertainty;
    if (cfg.robust_refinement) {
      // Warm start: the last solution when this vote's peak is where that solution was.
      ModelParams init = a.uni.params;
      if (have_last && last_fit.indirect == lines && !a.fixed_level) {
        bool near = true;
        for (int c = 0; c < 3; ++c) near = near && std::abs(last_fit.log_k[c] - init.log_k[c]) < 0.1;
        if (near) init.log_k = last_fit.log_k, init.log_s = lines ? last_fit.log_s : init.log_s;
      }
      fo.model = LightModel::SunUniformSky;
      const FitResult r = refine_fit(fit_set, init, fo);
      if (r.ok) a.uni = r;
      // Inliers of the refined solution (the peak is only bin-accurate).
      a.inliers = inliers_of(a.uni.params, LightModel::SunUniformSky, a.tol);
      a.support = weight_of(a.inliers) / std::max(1e-12, weight_of(candidates));
    }
    a.ok = static_cast<int>(a.inliers.size()) >= cfg.min_inliers;
    if (!a.ok) a.why = "the refined fit keeps too few inliers";
  }

  // The albedo-prior level (log S per channel) of the samples at params p
  // with G; NaN where it is undefined.
  std::array<double, 3> prior_log_level(const std::vector<const Sample*>& samples, const ModelParams& p,
                                        double albedo) {
    stride_subsample(samples, std::max(cfg.refine_max_samples, 1000), fit_set);
    auto prior = albedo_prior_level(fit_set, p, LightModel::SunUniformSky, albedo);
    if (cfg.white_balance && std::isfinite(prior[0] + prior[1] + prior[2])) {
      // The albedo is grey but the ground need not be: per channel it would
      // carry the ground's colour into S (a red brick's S_red too high, so G's
      // share of its shadowed red light too small). The camera is white-
      // balanced (docs: "Level and white balance"), so the up-facing
      // irradiance S (1 + s_z k) is grey: the albedo sets only its luminance.
      std::array<double, 3> k{};
      for (int c = 0; c < 3; ++c) k[c] = std::exp(p.log_k[c]);
      prior = white_balanced(prior, k, sun_z);
    }
    std::array<double, 3> out{};
    for (int c = 0; c < 3; ++c) out[c] = std::isfinite(prior[c]) && prior[c] > 0 ? std::log(prior[c]) : NAN;
    return out;
  }

  // G at the albedo prior's level, held fixed in each fit. The prior's level
  // S = median (pi P_lit / albedo - G_lit) / (V + (n.s) k) depends on k, and
  // k with G depends on S, so the two are iterated to their fixed point
  // (kFixedLevelRounds rounds; each moves k by the interreflected share's
  // change, tens of percent at first, within the robust fit's basin). Starts
  // from the ratio vote's peak and its inliers.
  static constexpr int kFixedLevelRounds = 4;
  Attempt fixed_level_attempt(const Attempt& ratio, double albedo) {
    Attempt a;
    a.lines = true;
    a.fixed_level = true;
    a.peak = ratio.peak;
    a.peak.indirect = true;
    a.tol = std::max(ratio.tol, cfg.inlier_log_tol);
    a.inliers = inliers_of(ratio.peak, LightModel::SunUniformSky, a.tol);
    if (static_cast<int>(a.inliers.size()) < cfg.min_inliers) {
      a.why = "too few samples near the ratio vote's peak";
      return a;
    }
    a.uni.params = a.peak;
    for (int round = 0; round < kFixedLevelRounds; ++round) {
      const auto log_s = prior_log_level(a.inliers, a.uni.params, albedo);
      if (!(std::isfinite(log_s[0]) && std::isfinite(log_s[1]) && std::isfinite(log_s[2]))) {
        a.why = "no albedo-prior level from the lit pixels";
        return a;
      }
      a.peak.log_s = a.uni.params.log_s = log_s;
      a.peak.log_k = a.uni.params.log_k;
      if (!cfg.robust_refinement) break;  // the peak's k at the prior's level
      refine_attempt(a, round == kFixedLevelRounds - 1);
    }
    a.tol = spread_tolerance(a.uni.params);
    a.inliers = inliers_of(a.uni.params, LightModel::SunUniformSky, a.tol);
    a.support = weight_of(a.inliers) / std::max(1e-12, weight_of(candidates));
    a.ok = static_cast<int>(a.inliers.size()) >= cfg.min_inliers && a.support >= cfg.min_support;
    if (!a.ok) a.why = "the fixed-level fit with G keeps too few inliers";
    return a;
  }

  // Why G looks unreliable for the line attempt (empty: it looks fine).
  // implied_albedo: the median lit albedo the line solution implies (NaN when
  // not computed).
  std::string indirect_doubt(const Attempt& ln, const Attempt& ratio, double& implied_albedo) const {
    implied_albedo = NAN;
    std::ostringstream os;
    os.precision(3);
    if (!ln.ok) return "its vote has no consistent peak (" + ln.why + ")";
    if (ratio.ok && ln.support < cfg.min_line_support_ratio * ratio.support) {
      os << "its fit keeps support " << ln.support << " against " << ratio.support << " without G";
      return os.str();
    }
    // Per channel: one channel's level can run away on its own (its k with it).
    std::array<std::vector<double>, 3> share;
    std::vector<double> albedo;
    albedo.reserve(ln.inliers.size());
    const ModelParams& p = ln.uni.params;
    for (const Sample* x : ln.inliers) {
      if (!x->has_indirect) continue;
      double al = 0;
      for (int c = 0; c < 3; ++c) {
        const double S = std::exp(p.log_s[c]), k = std::exp(p.log_k[c]);
        share[static_cast<std::size_t>(c)].push_back(x->g_shadow[c] / (S * x->v_shadow + x->g_shadow[c]));
        al += std::numbers::pi * x->p_lit[c] / (S * (x->v_lit + x->cos_sun * k) + x->g_lit[c]) / 3;
      }
      albedo.push_back(al);
    }
    if (albedo.empty()) return "no inlier carries it";
    const auto median = [](std::vector<double>& v) {
      auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
      std::nth_element(v.begin(), mid, v.end());
      return *mid;
    };
    const double m_albedo = median(albedo);
    implied_albedo = m_albedo;
    static const char* const kChannel[] = {"red", "green", "blue"};
    for (int c = 0; c < 3; ++c) {
      const double m_share = median(share[static_cast<std::size_t>(c)]);
      if (m_share > cfg.max_indirect_share) {
        os << "it would be " << 100 * m_share << " % of the shadowed irradiance in " << kChannel[c];
        return os.str();
      }
    }
    if (m_albedo < cfg.min_implied_albedo || m_albedo > cfg.max_implied_albedo) {
      os << "its level implies a lit albedo of " << m_albedo;
      return os.str();
    }
    return {};
  }

  // Steps 4-6: which vote explains the window -- the ratio vote (G ignored),
  // the line vote (G with a free level) or G at a fixed level -- and, when G
  // is used, whether it earns its place against the ratio model.
  struct AttemptChoice {
    Attempt chosen;
    std::string note;                      // appended to the reason
    std::array<double, 3> indirect_var{};  // variance of log k from G (see docs)
    std::array<double, 3> level_var{};     // k's squared relative sigma from G's doubtful level (bracket_var)
  };
  AttemptChoice choose_attempt(TimePoint t, bool have_lines, double eff) {
    AttemptChoice out;
    // The ratio attempt is refined only when it is the one used.
    Attempt ratio = attempt(false, !have_lines);
    if (!have_lines) {
      out.chosen = std::move(ratio);
      return out;
    }
    Attempt ln = attempt(true);
    double implied_albedo = NAN;
    const std::string doubt = indirect_doubt(ln, ratio, implied_albedo);
    if (doubt.empty()) {
      out.chosen = std::move(ln);
      // The scene's albedo, as trusted lines measure it: the level prior for
      // frames whose own lines are doubtful.
      have_scene_albedo = true;
      scene_albedo = implied_albedo;
      scene_albedo_t = t;
    } else {
      // The lines' level is doubtful, not G itself: keep G at the albedo
      // prior's level; only without any usable fit drop G.
      const double albedo = albedo_for(t);
      Attempt fixed = fixed_level_attempt(ratio, albedo);
      if (fixed.ok && ln.ok) out.level_var = bracket_var(ln, fixed, eff);
      if (fixed.ok) {
        std::ostringstream os;
        os.precision(3);
        os << "; line level doubtful (" << doubt << "): G at the level of albedo " << albedo
           << (albedo == cfg.albedo_prior ? " (the prior)" : " (the scene's, from trusted lines)");
        out.note = os.str();
        out.chosen = std::move(fixed);
      } else {
        out.note = "; indirect light unreliable (" + doubt + "): ratio vote without G";
        out.chosen = std::move(ratio);
        if (out.chosen.ok) refine_attempt(out.chosen);
        return out;
      }
    }
    if (out.chosen.ok) indirect_must_earn_its_place(ratio, eff, out);
    return out;
  }

  // G's level bracket when the lines' own level is doubtful (level_bracket.hpp):
  // the lines' BIC weight against the fixed level on the window's candidates
  // (their free level costs 3 parameters). Only the published uncertainty
  // carries it: the sun test asks whether the shadows are a sun, which either
  // level answers, and the filter's change gate must still see a cloud (with
  // it, agc-gusty's cloud step was not followed).
  std::array<double, 3> bracket_var(const Attempt& lines, const Attempt& fixed, double eff) const {
    const double tol = std::max(lines.tol, fixed.tol);
    const double bic_lines = robust_bic(candidates, lines.uni.params, LightModel::SunUniformSky, 6, tol, eff);
    const double bic_fixed = robust_bic(candidates, fixed.uni.params, LightModel::SunUniformSky, 3, tol, eff);
    const auto cap = k_at_indirect_share(fixed.inliers, cfg.max_indirect_share);
    return level_bracket_var(lines.uni.params.log_k, fixed.uni.params.log_k, cap,
                             bic_weight(bic_lines, bic_fixed));
  }

  // G must earn its place: the model with G (and its level) is kept only when
  // its BIC beats the ratio model's on the same samples and tolerance. A scene
  // without interreflection (or whose G is wrong) fits better without it.
  void indirect_must_earn_its_place(const Attempt& ratio, double eff, AttemptChoice& out) {
    // The ratio vote's attempt, refined now (its peak and inliers are this
    // frame's already; `ratio` is intact when G was chosen).
    Attempt plain = ratio;
    if (plain.ok) refine_attempt(plain);
    if (!plain.ok) return;
    const Attempt& with_g = out.chosen;
    const double tol = std::max(with_g.tol, plain.tol);
    const int level_params = with_g.fixed_level ? 0 : 3;
    const double bic_g =
        robust_bic(candidates, with_g.uni.params, LightModel::SunUniformSky, 3 + level_params, tol, eff);
    const double bic_plain = robust_bic(candidates, plain.uni.params, LightModel::SunUniformSky, 3, tol, eff);
    // The two fits disagree by G's correction d: as a mixture weighted by
    // their BIC evidence its spread is w (1 - w) d^2, and G, when used, is
    // itself known to indirect_rel_sigma of its size.
    const double w = bic_weight(bic_g, bic_plain);
    for (int c = 0; c < 3; ++c) {
      const double d = with_g.uni.params.log_k[c] - plain.uni.params.log_k[c];
      out.indirect_var[c] = w * (1 - w) * d * d;
      if (bic_g < bic_plain) out.indirect_var[c] += std::pow(cfg.indirect_rel_sigma * d, 2);
    }
    std::ostringstream os;
    os.precision(4);
    if (!(bic_g < bic_plain)) {
      os << "; G not supported by the evidence (BIC " << bic_g << " with it, " << bic_plain
         << " without): ratio vote without G";
      out.note = os.str();
      out.chosen = std::move(plain);
    } else {
      os << "; G supported (BIC " << bic_g << " with it, " << bic_plain << " without)";
      out.note += os.str();
    }
  }

  // Weight of model a in the two-model mixture exp(-BIC / 2) of a and b.
  static double bic_weight(double bic_a, double bic_b) {
    return 1.0 / (1.0 + std::exp(std::clamp(0.5 * (bic_a - bic_b), -50.0, 50.0)));
  }

  // Step 7: no sun, the uniform or the gradient sky. The gradient is fitted
  // when the sky moments vary; the published sky follows sky_choice.
  struct SkyFit {
    bool sun = true;  // false: the BIC prefers no sun (why says so)
    LightModel model = LightModel::SunUniformSky;
    FitResult best;
    std::array<double, 3> model_var{};  // variance of log k from the sky model's choice
    std::string why;
  };
  SkyFit choose_sky(const Attempt& chosen, double eff) {
    SkyFit out;
    const FitResult& uni = chosen.uni;
    const double tol = chosen.tol;
    const int level_params = chosen.lines && !chosen.fixed_level ? 3 : 0;
    const double bic_sky = robust_bic(candidates, uni.params, LightModel::SkyOnly, 0, tol, eff);
    const double bic_uni =
        robust_bic(candidates, uni.params, LightModel::SunUniformSky, 3 + level_params, tol, eff);
    std::ostringstream why;
    why.precision(4);
    if (bic_sky <= bic_uni) {
      out.sun = false;
      out.why =
          "SkyOnly: BIC prefers no sun (" + std::to_string(bic_sky) + " <= " + std::to_string(bic_uni) + ")";
      return out;
    }
    out.best = uni;
    why << "SunUniformSky: BIC " << bic_uni << " < SkyOnly " << bic_sky;
    double bic_difference = NAN;  // BIC_uniform - BIC_gradient; NaN: gradient not fitted
    double bic_grad = INFINITY;
    FitResult grad;
    const double spread = moment_spread(chosen.inliers);
    if (cfg.allow_gradient_sky && cfg.robust_refinement && spread < cfg.min_moment_spread) {
      why << "; gradient not fitted (sky-moment spread " << spread << " < " << cfg.min_moment_spread << ")";
    } else if (cfg.allow_gradient_sky && cfg.robust_refinement) {
      FitOptions fo = fit_options(chosen.inliers, uni.params, chosen.lines, chosen.fixed_level);
      fo.model = LightModel::SunGradientSky;  // fit_set: the inliers, strided by fit_options
      ModelParams init = uni.params;
      if (have_last && last_fit.indirect == chosen.lines) init.g = std::clamp(last_fit.g, -3.0, 1.5);
      if (chosen.fixed_level) init.log_s = uni.params.log_s;
      grad = refine_fit(fit_set, init, fo);
      if (grad.ok)
        bic_grad =
            robust_bic(candidates, grad.params, LightModel::SunGradientSky, 4 + level_params, tol, eff);
      if (grad.ok && std::isfinite(bic_grad)) {
        bic_difference = bic_uni - bic_grad;
        // The two sky models as a mixture weighted by their BIC evidence: its
        // spread w (1 - w) (log k_grad - log k_uni)^2 is the part of k's
        // uncertainty that the choice between them carries.
        const double w = bic_weight(bic_grad, bic_uni);
        for (int c = 0; c < 3; ++c) {
          const double d = grad.params.log_k[c] - uni.params.log_k[c];
          out.model_var[c] = w * (1 - w) * d * d;
        }
      }
    }
    // The published sky changes only on evidence that persists over frames.
    const LightModel sky = sky_choice.decide(bic_difference, cfg.bic_margin, cfg.model_switch_frames);
    if (sky == LightModel::SunGradientSky && std::isfinite(bic_difference)) {
      out.model = LightModel::SunGradientSky;
      out.best = grad;
      why.str("");
      why << "SunGradientSky: BIC " << bic_grad << " vs SunUniformSky " << bic_uni << " < SkyOnly " << bic_sky
          << " (g = " << grad.params.g << ")";
    } else if (std::isfinite(bic_difference)) {
      why << "; gradient model "
          << (bic_difference > cfg.bic_margin ? "not yet supported over " : "not supported, ")
          << cfg.model_switch_frames << " frames (BIC " << bic_grad << ")";
    }
    out.why = why.str();
    return out;
  }

  // Step 7b: the frame's log k through the temporal filter; returns the
  // published sigma of log k (the filter's plus the systematic terms).
  std::array<double, 3> filter_ratio(TimePoint t, FitResult& best,
                                     const std::array<double, 3>& systematic_var, std::string& why) {
    std::array<double, 3> sigma{};
    for (int c = 0; c < 3; ++c)
      sigma[c] = std::isfinite(best.sigma_log_k[c]) ? best.sigma_log_k[c] : window.k_axis().width();
    if (cfg.filter_ratio) {
      RatioFilterParams fp;
      fp.drift_per_sqrt_s = cfg.filter_drift_per_sqrt_s;
      fp.change_sigmas = cfg.filter_change_sigmas;
      fp.forgetting_s = cfg.forgetting_s;
      const RatioFilterOutput f = ratio_filter.update(t, best.params.log_k, sigma, systematic_var, fp);
      best.params.log_k = f.log_k;
      sigma = f.sigma_log_k;
      if (f.change) why += "; k changed: the filter follows the frame";
    }
    // Systematic terms are the same in every frame: not averaged by the filter.
    // V_sky's shared error is no change of the light either, but it does not
    // vary between frames, so the change gate need not allow for it.
    const double v2 = cfg.vsky_rel_sigma * cfg.vsky_rel_sigma;
    for (int c = 0; c < 3; ++c) sigma[c] = std::sqrt(sigma[c] * sigma[c] + systematic_var[c] + v2);
    return sigma;
  }

  // Step 8: the level S per channel -- the lines' (free or fixed) or the
  // albedo prior's over the inliers; false when it is not positive and finite.
  // A fixed-level fit publishes the albedo prior's level, not the level its G
  // was held at: that albedo switches between the prior and the scene's (from
  // trusted lines) as the lines come and go, and the light would step by
  // their ratio (x0.66 for 0.25 -> 0.38) with no change of gain or light.
  // The scene's albedo only sets how much of the shadowed light G claims.
  bool level_of(const Attempt& chosen, const SkyFit& sky, std::array<double, 3>& S, std::string& why) {
    if (chosen.lines && !chosen.fixed_level) {
      for (int c = 0; c < 3; ++c) S[c] = std::exp(sky.best.params.log_s[c]);
      why += "; level from the indirect-light lines";
    } else {
      stride_subsample(chosen.inliers, std::max(cfg.refine_max_samples, 1000),
                       fit_set);  // a median: a stride will do
      S = albedo_prior_level(fit_set, sky.best.params, sky.model, cfg.albedo_prior);
      std::ostringstream os;
      os << "; level from the albedo prior " << cfg.albedo_prior;
      why += os.str();
    }
    for (int c = 0; c < 3; ++c)
      if (!(S[c] > 0) || !std::isfinite(S[c])) return false;
    return true;
  }

  Illumination estimate(TimePoint t, std::int64_t idx, const SunInput& sun, const cv::Vec3d& s,
                        const ExposureInput& ex, double level) {
    // 3. The window's evidence; the ratio vote always, the line vote when G is carried.
    window.candidates(t, candidates);
    const std::int64_t votes = window.votes();
    const bool have_lines = cfg.use_indirect && window.line_votes() > 0 && window.line_votes() * 2 >= votes;
    const auto inlier_count = [&](std::size_t n) {
      // Inliers among the judged samples, scaled to all votes of the window.
      return static_cast<std::int64_t>(
          std::llround(static_cast<double>(n) * static_cast<double>(votes) /
                       static_cast<double>(std::max<std::size_t>(1, candidates.size()))));
    };
    // Samples of one image cell share their errors: the BICs count cells.
    const double eff = cell_fraction(candidates);

    // 4-6. Peak, inliers and uniform fit; G is used unless it looks unreliable.
    AttemptChoice choice = choose_attempt(t, have_lines, eff);
    Attempt& chosen = choice.chosen;
    if (!chosen.ok) {
      Illumination out = no_sun("SkyOnly: no consistent shadow evidence (" + chosen.why + ")" + choice.note,
                                sun, s, ex, level, t, idx);
      out.votes = votes;
      out.inliers = inlier_count(chosen.inliers.size());
      return out;
    }

    // 7. Model selection by BIC (samples counted as cells), with hysteresis.
    SkyFit sky = choose_sky(chosen, eff);
    if (!sky.sun) return sky_only(sky.why + choice.note, sun, s, ex, level, t, idx, SunPresence::Absent);
    if (sky.model == LightModel::SunGradientSky)
      chosen.inliers = inliers_of(sky.best.params, sky.model, chosen.tol);
    have_last = true;
    last_fit = sky.best.params;
    std::string why = sky.why;

    // 7b. Temporal filter; the systematic terms of the sky model and of G.
    std::array<double, 3> systematic_var{};
    for (int c = 0; c < 3; ++c) systematic_var[c] = sky.model_var[c] + choice.indirect_var[c];
    const std::array<double, 3> sigma_log_k = filter_ratio(t, sky.best, systematic_var, why);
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
    const bool level_ok = level_of(chosen, sky, S, why);
    why += choice.note;
    if (!level_ok)
      return sky_only("SkyOnly: no usable level from the lit pixels", sun, s, ex, level, t, idx,
                      SunPresence::Unknown);
    const std::size_t level_estimates = level_history.smooth(t, cfg.window_s, s[2], st.k, S);
    if (level_estimates > 1)
      why += "; level: median of the last " + std::to_string(level_estimates) + " estimates";
    st.sky_rel = cfg.white_balance ? white_balanced(S, st.k, s[2]) : S;

    // 9. Uncertainty, the sun test and confidence.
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
    if (chosen.fixed_level)  // G's level bracket: published, not tested (see bracket_var)
      for (int c = 0; c < 3; ++c)
        st.sigma_k[c] = st.k[c] * std::sqrt(sigma_log_k[c] * sigma_log_k[c] + choice.level_var[c]);
    st.confidence = estimate_confidence(chosen.support, chosen.inliers.size(), cfg.min_inliers,
                                        relative_sigma(st.k, st.sigma_k));
    st.votes = votes;
    st.inliers = inlier_count(chosen.inliers.size());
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
