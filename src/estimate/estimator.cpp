// IlluminationEstimator: screening, temporal evidence, vote, refinement, model
// selection and level (the steps are documented in docs/estimator.md).
#include "evidence.hpp"
#include "level.hpp"
#include "output.hpp"
#include "refine.hpp"
#include "sun_presence.hpp"

#include <algorithm>
#include <deque>
#include <numbers>
#include <numeric>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace probeless {

using namespace estimate_detail;

namespace {

struct ScreenCounts {
  std::int64_t total = 0, used = 0;
  std::array<std::int64_t, 8> rejected{};
};

std::string describe(const ScreenCounts& n) {
  static const char* names[] = {"",      "non-finite", "bad normal",        "grazing sun", "low sky view",
                                "black", "saturated",  "ratio out of range"};
  std::ostringstream os;
  os << n.total << " samples, none usable (";
  bool first = true;
  for (int i = 1; i < 8; ++i)
    if (n.rejected[i] > 0) {
      os << (first ? "" : ", ") << names[i] << " " << n.rejected[i];
      first = false;
    }
  os << ")";
  return os.str();
}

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

void validate(const EstimatorConfig& c) {
  auto fail = [](const char* what) { throw std::invalid_argument(std::string("estimate config: ") + what); };
  if (c.ratio_bins < 8 || c.ratio_bins > 65536) fail("ratio_bins must be in [8, 65536]");
  if (c.line_k_bins < 8 || c.line_s_bins < 8 || c.line_k_bins * c.line_s_bins > 1 << 20)
    fail("line_k_bins and line_s_bins must be >= 8 with a product <= 2^20");
  if (!(c.k_min > 0 && c.k_max > c.k_min)) fail("need 0 < k_min < k_max");
  if (!(c.s_min > 0 && c.s_max > c.s_min)) fail("need 0 < s_min < s_max");
  if (c.max_votes < 1 || c.max_line_votes < 1 || c.max_candidates < 1)
    fail("max_votes, max_line_votes and max_candidates must be >= 1");
  if (!(c.min_cos_sun > 0 && c.min_cos_sun < 1)) fail("min_cos_sun must be in (0, 1)");
  if (!(c.min_vsky > 0 && c.min_vsky < 1)) fail("min_vsky must be in (0, 1)");
  if (!(c.min_ratio > 0 && c.max_ratio < 1 && c.min_ratio < c.max_ratio))
    fail("need 0 < min_ratio < max_ratio < 1");
  if (!(c.loss_scale > 0) || !(c.inlier_log_tol > 0)) fail("loss_scale and inlier_log_tol must be > 0");
  if (!(c.max_inlier_log_tol >= c.inlier_log_tol) || !(c.inlier_spread_factor > 0))
    fail("need max_inlier_log_tol >= inlier_log_tol and inlier_spread_factor > 0");
  if (!(c.max_indirect_share > 0 && c.max_indirect_share <= 1) ||
      !(c.min_line_support_ratio >= 0 && c.min_line_support_ratio <= 1) ||
      !(c.min_implied_albedo >= 0 && c.max_implied_albedo > c.min_implied_albedo))
    fail(
        "indirect-light plausibility: max_indirect_share in (0, 1], min_line_support_ratio in [0, 1], "
        "0 <= min_implied_albedo < max_implied_albedo");
  if (c.refine_max_samples < 1 || c.keep_per_frame < 1)
    fail("refine_max_samples and keep_per_frame must be >= 1");
  if (!(c.forgetting_s > 0) || !(c.window_s > 0) || !(c.hold_max_s >= 0))
    fail("temporal constants must be > 0");
  if (!(c.albedo_prior > 0 && c.albedo_prior <= 1)) fail("albedo_prior must be in (0, 1]");
  if (!(c.level_prior_sigma > 0)) fail("level_prior_sigma must be > 0");
  if (!(c.sky_only_vsky > 0 && c.sky_only_vsky <= 1)) fail("sky_only_vsky must be in (0, 1]");
  if (!(c.ground_albedo >= 0 && c.ground_albedo <= 1)) fail("ground_albedo must be in [0, 1]");
  if (!(c.min_sun_ratio >= 0) || !(c.sun_test_sigmas >= 0) || !std::isfinite(c.min_sun_ratio) ||
      !std::isfinite(c.sun_test_sigmas))
    fail("min_sun_ratio and sun_test_sigmas must be finite and >= 0");
  if (c.min_inliers < 1 || !(c.min_support >= 0 && c.min_support < 1))
    fail("min_inliers >= 1, min_support in [0, 1)");
}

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

  // The level (luminance of the up-facing irradiance S (1 + s_z k), relative
  // to the exposure) of the recent sun estimates: the published level is their
  // median over window_s, so a frame whose lines fix the level badly does not
  // make the renderer's light flicker; a real change (a cloud, a gain step,
  // which the relative units already remove) shows within half the window.
  std::deque<std::pair<TimePoint, double>> level_history;
  std::vector<double> level_buf;
  void smooth_level(TimePoint t, double sun_z, const std::array<double, 3>& k, std::array<double, 3>& S,
                    std::ostringstream& why) {
    std::array<double, 3> up{};
    for (int c = 0; c < 3; ++c) up[c] = S[c] * (1 + std::max(0.0, sun_z) * k[c]);
    const double y = luminance(up);
    if (!(y > 0) || !std::isfinite(y)) return;
    while (!level_history.empty() && (!(level_history.back().first < t) ||
                                      seconds_between(level_history.front().first, t) > cfg.window_s))
      if (!(level_history.back().first < t))
        level_history.pop_back();  // time went backwards: start again
      else
        level_history.pop_front();
    level_history.emplace_back(t, y);
    level_buf.clear();
    for (const auto& e : level_history) level_buf.push_back(e.second);
    const auto mid = level_buf.begin() + static_cast<std::ptrdiff_t>(level_buf.size() / 2);
    std::nth_element(level_buf.begin(), mid, level_buf.end());
    const double scale = *mid / y;
    for (double& v : S) v *= scale;
    if (level_history.size() > 1)
      why << "; level: median of the last " << level_history.size() << " estimates";
  }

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
  }

  Illumination no_estimate(const std::string& why, const SunInput& sun, const cv::Vec3d& s, TimePoint t,
                           std::int64_t idx) {
    EstimateState none;
    none.reason = why;
    none.evidence_t = t;
    return make_illumination(none, sun, s, 1.0, t, idx, cfg);
  }

  // SkyOnly: grey (white-balanced) sky whose level comes from the frame median.
  Illumination sky_only(std::string why, const SunInput& sun, const cv::Vec3d& s, const ExposureInput& ex,
                        double level, TimePoint t, std::int64_t idx, SunPresence presence) {
    EstimateState st;
    st.model = LightModel::SkyOnly;
    st.presence = presence_memory.decide(presence, t, cfg.hold_max_s, why);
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
    st.confidence = median_y > 0 ? 0.5 : 0.25;
    state = st;
    have_state = true;
    return make_illumination(st, sun, s, level, t, idx, cfg);
  }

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
    const double level = std::isfinite(ex.level) && ex.level > 0 ? ex.level : 1.0;
    if (!s_ok)
      return no_estimate("no estimate: the sun direction is not a unit vector", sun, {0, 0, 1}, t, idx);
    if (!sun.above_horizon || s[2] <= 0) {
      window.clear();  // shadows of a sun below the horizon are not evidence
      return sky_only("SkyOnly: the sun is below the horizon", sun, s, ex, level, t, idx,
                      SunPresence::Absent);
    }

    // 1. Screen this frame's samples (a stride of at most max_votes of them).
    ScreenCounts counts;
    usable.clear();
    const std::size_t n_in = in.size();
    const double step =
        n_in > static_cast<std::size_t>(cfg.max_votes) ? static_cast<double>(n_in) / cfg.max_votes : 1.0;
    double next = 0;
    for (std::size_t i = 0; i < n_in; ++i) {
      ++counts.total;
      if (static_cast<double>(i) < next) continue;
      next += step;
      Sample p;
      const Reject r = prepare_sample(in[i], s, level, cfg, p);
      if (r == Reject::None) usable.push_back(p);
      ++counts.rejected[static_cast<int>(r)];
    }
    counts.used = static_cast<std::int64_t>(usable.size());

    // 2. Forget old evidence; add this frame's votes.
    window.advance(t);
    window.add(t, usable);

    if (counts.used == 0) {
      // No new evidence: hold the last sun estimate, stale, or fall back to SkyOnly.
      const std::string why = counts.total == 0 ? "no shadow samples" : describe(counts);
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

  void refine_attempt(Attempt& a) {
    const bool lines = a.lines;
    FitOptions fo = fit_options(a.inliers, a.peak, lines, a.fixed_level);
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
    const auto prior = albedo_prior_level(fit_set, p, LightModel::SunUniformSky, albedo);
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
      refine_attempt(a);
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

    // 4-6. Peak, inliers and uniform fit; G is used unless it looks unreliable.
    // The ratio attempt is refined only when it is the one used.
    Attempt ratio = attempt(false, !have_lines);
    std::string note;
    Attempt chosen;
    if (have_lines) {
      Attempt ln = attempt(true);
      double implied_albedo = NAN;
      const std::string doubt = indirect_doubt(ln, ratio, implied_albedo);
      if (doubt.empty()) {
        chosen = std::move(ln);
        // The scene's albedo, as trusted lines measure it: the level prior
        // for frames whose own lines are doubtful.
        have_scene_albedo = true;
        scene_albedo = implied_albedo;
        scene_albedo_t = t;
      } else {
        // The lines' level is doubtful, not G itself: keep G at the albedo
        // prior's level; only without any usable fit drop G.
        const double albedo = albedo_for(t);
        Attempt fixed = fixed_level_attempt(ratio, albedo);
        if (fixed.ok) {
          std::ostringstream os;
          os.precision(3);
          os << "; line level doubtful (" << doubt << "): G at the level of albedo " << albedo
             << (albedo == cfg.albedo_prior ? " (the prior)" : " (the scene's, from trusted lines)");
          note = os.str();
          chosen = std::move(fixed);
        } else {
          note = "; indirect light unreliable (" + doubt + "): ratio vote without G";
          chosen = std::move(ratio);
          if (chosen.ok) refine_attempt(chosen);
        }
      }
      // G must earn its place: the model with G (and its level) is kept only
      // when its BIC beats the ratio model's on the same samples and
      // tolerance. A scene without interreflection (or whose G is wrong)
      // fits better without it.
      if (chosen.ok && chosen.lines) {
        // The ratio vote's attempt, refined now (its peak and inliers are
        // this frame's already; `ratio` is intact when G was chosen).
        Attempt plain = ratio;
        if (plain.ok) refine_attempt(plain);
        if (plain.ok) {
          const double tol = std::max(chosen.tol, plain.tol);
          const int level_params = chosen.fixed_level ? 0 : 3;
          const double bic_g =
              robust_bic(candidates, chosen.uni.params, LightModel::SunUniformSky, 3 + level_params, tol);
          const double bic_plain =
              robust_bic(candidates, plain.uni.params, LightModel::SunUniformSky, 3, tol);
          std::ostringstream os;
          os.precision(4);
          if (!(bic_g < bic_plain)) {
            os << "; G not supported by the evidence (BIC " << bic_g << " with it, " << bic_plain
               << " without): ratio vote without G";
            note = os.str();
            chosen = std::move(plain);
          } else {
            os << "; G supported (BIC " << bic_g << " with it, " << bic_plain << " without)";
            note += os.str();
          }
        }
      }
    } else {
      chosen = std::move(ratio);
    }
    if (!chosen.ok) {
      Illumination out = no_sun("SkyOnly: no consistent shadow evidence (" + chosen.why + ")" + note, sun, s,
                                ex, level, t, idx);
      out.votes = votes;
      out.inliers = inlier_count(chosen.inliers.size());
      return out;
    }
    const bool use_lines = chosen.lines;
    const bool fixed_level = chosen.fixed_level;
    std::vector<const Sample*>& inl = chosen.inliers;
    const double tol = chosen.tol;
    FitResult uni = chosen.uni;

    // 7. Model selection by BIC; the gradient model when the moments allow it.
    FitOptions fo = fit_options(inl, uni.params, use_lines, fixed_level);
    const double bic_sky = robust_bic(candidates, uni.params, LightModel::SkyOnly, 0, tol);
    const int level_params = use_lines && !fixed_level ? 3 : 0;
    const double bic_uni =
        robust_bic(candidates, uni.params, LightModel::SunUniformSky, 3 + level_params, tol);
    LightModel model = LightModel::SunUniformSky;
    FitResult best = uni;
    std::ostringstream why;
    why.precision(4);
    if (bic_sky <= bic_uni) {
      return sky_only("SkyOnly: BIC prefers no sun (" + std::to_string(bic_sky) +
                          " <= " + std::to_string(bic_uni) + ")" + note,
                      sun, s, ex, level, t, idx, SunPresence::Absent);
    }
    why << "SunUniformSky: BIC " << bic_uni << " < SkyOnly " << bic_sky;
    const double spread = moment_spread(inl);
    if (cfg.allow_gradient_sky && cfg.robust_refinement) {
      if (spread < cfg.min_moment_spread) {
        why << "; gradient not fitted (sky-moment spread " << spread << " < " << cfg.min_moment_spread << ")";
      } else {
        fo.model = LightModel::SunGradientSky;  // fit_set: inl, strided by fit_options
        ModelParams init = uni.params;
        if (have_last && last_fit.indirect == use_lines) init.g = std::clamp(last_fit.g, -3.0, 1.5);
        if (fixed_level) init.log_s = uni.params.log_s;
        const FitResult grad = refine_fit(fit_set, init, fo);
        const double bic_grad =
            grad.ok ? robust_bic(candidates, grad.params, LightModel::SunGradientSky, 4 + level_params, tol)
                    : INFINITY;
        if (bic_grad + cfg.bic_margin < bic_uni) {
          model = LightModel::SunGradientSky;
          best = grad;
          why.str("");
          why << "SunGradientSky: BIC " << bic_grad << " < SunUniformSky " << bic_uni << " < SkyOnly "
              << bic_sky << " (g = " << grad.params.g << ")";
        } else {
          why << "; gradient model not supported (BIC " << bic_grad << ")";
        }
      }
    }
    if (model == LightModel::SunGradientSky) inl = inliers_of(best.params, model, tol);
    have_last = true;
    last_fit = best.params;
    if (tol > cfg.inlier_log_tol) why << "; inlier tolerance widened to the data's spread: " << tol;

    // 8. Level: line intersection (with the albedo prior as its prior) or the albedo prior.
    EstimateState st;
    st.model = model;
    st.gradient = best.params.g;
    for (int c = 0; c < 3; ++c) st.k[c] = std::exp(best.params.log_k[c]);
    std::array<double, 3> S{};
    if (use_lines) {
      for (int c = 0; c < 3; ++c) S[c] = std::exp(best.params.log_s[c]);
      if (!fixed_level) why << "; level from the indirect-light lines";
    } else {
      stride_subsample(inl, std::max(cfg.refine_max_samples, 1000), fit_set);  // a median: a stride will do
      S = albedo_prior_level(fit_set, best.params, model, cfg.albedo_prior);
      why << "; level from the albedo prior " << cfg.albedo_prior;
    }
    why << note;
    for (int c = 0; c < 3; ++c)
      if (!(S[c] > 0) || !std::isfinite(S[c]))
        return sky_only("SkyOnly: no usable level from the lit pixels", sun, s, ex, level, t, idx,
                        SunPresence::Unknown);
    smooth_level(t, s[2], st.k, S, why);
    st.sky_rel = cfg.white_balance ? white_balanced(S, st.k, s[2]) : S;

    // 9. Uncertainty and confidence.
    double rel = 0;
    for (int c = 0; c < 3; ++c) {
      const double sl = std::isfinite(best.sigma_log_k[c]) ? best.sigma_log_k[c] : window.k_axis().width();
      st.sigma_k[c] = st.k[c] * sl;
      rel += sl / 3;
    }
    if (const SunTest test = test_fitted_sun(st, cfg); test.presence != SunPresence::Present) {
      if (test.presence == SunPresence::Unknown)
        if (auto held = held_sun(test.why, sun, s, level, t, idx)) return *held;
      return sky_only("SkyOnly: " + test.why + " (" + why.str() + ")", sun, s, ex, level, t, idx,
                      test.presence);
    }
    const double enough = std::min(1.0, static_cast<double>(inl.size()) / (4.0 * cfg.min_inliers));
    st.confidence = chosen.support * enough * std::exp(-rel / 0.05);
    st.votes = votes;
    st.inliers = inlier_count(inl.size());
    st.reason = why.str();
    st.evidence_t = t;
    presence_memory.decide(SunPresence::Present, t, cfg.hold_max_s, st.reason);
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
