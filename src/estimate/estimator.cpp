// IlluminationEstimator: screening, temporal evidence, vote, refinement, model
// selection and level (the steps are documented in docs/estimator.md).
#include "accumulator.hpp"
#include "level.hpp"
#include "output.hpp"
#include "refine.hpp"

#include <algorithm>
#include <deque>
#include <numbers>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace probeless {

using namespace estimate_detail;

namespace {

// The evidence one frame contributed: its votes and a subsample for refinement.
struct FrameEvidence {
  TimePoint t;
  Histograms ratio;  // 1-D vote
  Histograms lines;  // 2-D vote (empty without indirect light)
  std::vector<Sample> kept;
  std::int64_t votes = 0;
  std::int64_t line_votes = 0;
};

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
template <typename T>
std::vector<T> stride_subsample(std::vector<T> v, int limit) {
  if (limit <= 0 || static_cast<int>(v.size()) <= limit) return v;
  std::vector<T> out;
  out.reserve(static_cast<std::size_t>(limit));
  const double step = static_cast<double>(v.size()) / limit;
  for (int i = 0; i < limit; ++i) out.push_back(v[static_cast<std::size_t>(i * step)]);
  return out;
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
  if (c.max_votes < 1) fail("max_votes must be >= 1");
  if (!(c.min_cos_sun > 0 && c.min_cos_sun < 1)) fail("min_cos_sun must be in (0, 1)");
  if (!(c.min_vsky > 0 && c.min_vsky < 1)) fail("min_vsky must be in (0, 1)");
  if (!(c.min_ratio > 0 && c.max_ratio < 1 && c.min_ratio < c.max_ratio))
    fail("need 0 < min_ratio < max_ratio < 1");
  if (!(c.loss_scale > 0) || !(c.inlier_log_tol > 0)) fail("loss_scale and inlier_log_tol must be > 0");
  if (c.refine_max_samples < 1 || c.keep_per_frame < 1)
    fail("refine_max_samples and keep_per_frame must be >= 1");
  if (!(c.forgetting_s > 0) || !(c.window_s > 0) || !(c.hold_max_s >= 0))
    fail("temporal constants must be > 0");
  if (!(c.albedo_prior > 0 && c.albedo_prior <= 1)) fail("albedo_prior must be in (0, 1]");
  if (!(c.level_prior_sigma > 0)) fail("level_prior_sigma must be > 0");
  if (!(c.sky_only_vsky > 0 && c.sky_only_vsky <= 1)) fail("sky_only_vsky must be in (0, 1]");
  if (!(c.ground_albedo >= 0 && c.ground_albedo <= 1)) fail("ground_albedo must be in [0, 1]");
  if (c.min_inliers < 1 || !(c.min_support >= 0 && c.min_support < 1))
    fail("min_inliers >= 1, min_support in [0, 1)");
}

struct IlluminationEstimator::Impl {
  EstimatorConfig cfg;
  LogAxis k_axis, lk_axis, ls_axis;
  std::deque<FrameEvidence> frames;
  bool have_state = false;
  EstimateState state;

  explicit Impl(const EstimatorConfig& c) { configure(c); }
  void configure(const EstimatorConfig& c) {
    validate(c);
    cfg = c;
    k_axis = LogAxis(c.k_min, c.k_max, c.ratio_bins);
    lk_axis = LogAxis(c.k_min, c.k_max, c.line_k_bins);
    ls_axis = LogAxis(c.s_min, c.s_max, c.line_s_bins);
    frames.clear();
    have_state = false;
  }

  Illumination no_estimate(const std::string& why, const SunInput& sun, const cv::Vec3d& s, TimePoint t,
                           std::int64_t idx) {
    EstimateState none;
    none.reason = why;
    none.evidence_t = t;
    return make_illumination(none, sun, s, 1.0, t, idx, cfg);
  }

  // SkyOnly: grey (white-balanced) sky whose level comes from the frame median.
  Illumination sky_only(const std::string& why, const SunInput& sun, const cv::Vec3d& s,
                        const ExposureInput& ex, double level, TimePoint t, std::int64_t idx) {
    EstimateState st;
    st.model = LightModel::SkyOnly;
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

  Illumination update(TimePoint t, std::int64_t idx, const std::vector<ShadowSample>& in, const SunInput& sun,
                      const ExposureInput& ex) {
    cv::Vec3d s = sun.direction_enu;
    const double sn = cv::norm(s);
    const bool s_ok = std::isfinite(sn) && sn > 0.5 && sn < 1.5;
    if (s_ok) s /= sn;
    const double level = std::isfinite(ex.level) && ex.level > 0 ? ex.level : 1.0;
    if (!s_ok)
      return no_estimate("no estimate: the sun direction is not a unit vector", sun, {0, 0, 1}, t, idx);
    if (!sun.above_horizon || s[2] <= 0) {
      frames.clear();  // shadows of a sun below the horizon are not evidence
      return sky_only("SkyOnly: the sun is below the horizon", sun, s, ex, level, t, idx);
    }

    // 1. Screen this frame's samples.
    ScreenCounts counts;
    std::vector<Sample> usable;
    usable.reserve(in.size());
    for (const auto& smp : in) {
      ++counts.total;
      Sample p;
      const Reject r = prepare_sample(smp, s, level, cfg, p);
      if (r == Reject::None) usable.push_back(p);
      ++counts.rejected[static_cast<int>(r)];
    }
    usable = stride_subsample(std::move(usable), cfg.max_votes);
    counts.used = static_cast<std::int64_t>(usable.size());

    // 2. Forget old evidence; add this frame's votes.
    while (!frames.empty() && seconds_between(frames.front().t, t) > cfg.window_s) frames.pop_front();
    if (!usable.empty()) {
      FrameEvidence fe;
      fe.t = t;
      fe.votes = counts.used;
      fe.ratio.clear(cfg.ratio_bins);
      vote_ratio(usable, k_axis, fe.ratio);
      fe.line_votes =
          std::count_if(usable.begin(), usable.end(), [](const Sample& x) { return x.has_indirect; });
      if (fe.line_votes > 0) {
        fe.lines.clear(cfg.line_k_bins * cfg.line_s_bins);
        vote_lines(usable, lk_axis, ls_axis, fe.lines);
      }
      fe.kept = stride_subsample(std::move(usable), cfg.keep_per_frame);
      frames.push_back(std::move(fe));
    }

    if (counts.used == 0) {
      // No new evidence: hold the last estimate, stale, or fall back to SkyOnly.
      const std::string why = counts.total == 0 ? "no shadow samples" : describe(counts);
      if (have_state && state.model != LightModel::None &&
          seconds_between(state.evidence_t, t) <= cfg.hold_max_s) {
        Illumination held = make_illumination(state, sun, s, level, t, idx, cfg);
        held.stale = true;
        held.reason = state.reason + " [stale: " + why + "]";
        return held;
      }
      return sky_only("SkyOnly: no consistent shadow evidence (" + why + ")", sun, s, ex, level, t, idx);
    }
    return estimate(t, idx, sun, s, ex, level);
  }

  Illumination estimate(TimePoint t, std::int64_t idx, const SunInput& sun, const cv::Vec3d& s,
                        const ExposureInput& ex, double level) {
    // 3. Combine the window's votes with exponential forgetting.
    Histograms ratio, lines;
    ratio.clear(cfg.ratio_bins);
    std::int64_t votes = 0, line_votes = 0;
    std::vector<const Sample*> candidates;
    for (auto& fe : frames) {
      const float w = static_cast<float>(std::exp(-seconds_between(fe.t, t) / cfg.forgetting_s));
      ratio.add_scaled(fe.ratio, w);
      if (fe.line_votes > 0) lines.add_scaled(fe.lines, w);
      votes += fe.votes;
      line_votes += fe.line_votes;
      for (auto& k : fe.kept) {
        k.weight = w;
        candidates.push_back(&k);
      }
    }
    const bool use_lines = cfg.use_indirect && line_votes * 2 >= votes && !lines.bins.empty();

    // 4. Peak per channel.
    ModelParams peak;
    for (int c = 0; c < 3; ++c) {
      const Peak p = use_lines ? find_peak_2d(lines.channel(c), lk_axis, ls_axis)
                               : find_peak_1d(ratio.channel(c), k_axis);
      if (!p.found)
        return sky_only("SkyOnly: no consistent shadow evidence (no vote peak)", sun, s, ex, level, t, idx);
      peak.log_k[c] = std::log(p.k);
      peak.log_s[c] = use_lines ? std::log(p.s) : 0.0;
    }

    // 5. Inliers of the peak: every channel within the tolerance.
    auto inliers_of = [&](const ModelParams& p, LightModel m) {
      std::vector<const Sample*> out;
      for (const Sample* x : candidates) {
        bool ok = true;
        for (int c = 0; c < 3 && ok; ++c) {
          const double e = residual(*x, c, p, m);
          ok = std::isfinite(e) && std::abs(e) <= cfg.inlier_log_tol;
        }
        if (ok) out.push_back(x);
      }
      return out;
    };
    auto weight_of = [](const std::vector<const Sample*>& v) {
      return std::accumulate(v.begin(), v.end(), 0.0,
                             [](double a, const Sample* x) { return a + x->weight; });
    };
    std::vector<const Sample*> inl = inliers_of(peak, LightModel::SunUniformSky);
    const double support = weight_of(inl) / std::max(1e-12, weight_of(candidates));
    const auto inlier_count = [&](const std::vector<const Sample*>& v) {
      // Inliers among the kept samples, scaled to all votes of the window.
      return static_cast<std::int64_t>(
          std::llround(static_cast<double>(v.size()) * votes / std::max<std::size_t>(1, candidates.size())));
    };
    if (static_cast<int>(inl.size()) < cfg.min_inliers || support < cfg.min_support) {
      std::ostringstream os;
      os << "SkyOnly: no consistent shadow evidence (" << inl.size() << " of " << candidates.size()
         << " samples support the strongest peak)";
      Illumination out = sky_only(os.str(), sun, s, ex, level, t, idx);
      out.votes = votes;
      out.inliers = inlier_count(inl);
      return out;
    }

    // 6. Refine the uniform model; the gradient model when the moments allow it.
    FitOptions fo;
    fo.robust = true;
    fo.loss_scale = cfg.loss_scale;
    fo.fit_level = use_lines;
    fo.level_prior_sigma = cfg.level_prior_sigma;
    const auto prior = albedo_prior_level(inl, peak, LightModel::SunUniformSky, cfg.albedo_prior);
    for (int c = 0; c < 3; ++c)
      fo.log_s_prior[c] = std::isfinite(prior[c]) ? std::log(prior[c]) : peak.log_s[c];
    std::vector<const Sample*> fit_set = stride_subsample(inl, cfg.refine_max_samples);

    FitResult uni;
    uni.params = peak;
    if (!use_lines) uni.params.log_s = {0, 0, 0};
    if (cfg.robust_refinement) {
      fo.model = LightModel::SunUniformSky;
      const FitResult r = refine_fit(fit_set, uni.params, fo);
      if (r.ok) uni = r;
    }
    const double bic_sky = robust_bic(candidates, uni.params, LightModel::SkyOnly, 0, cfg.inlier_log_tol);
    const int level_params = use_lines ? 3 : 0;
    const double bic_uni =
        robust_bic(candidates, uni.params, LightModel::SunUniformSky, 3 + level_params, cfg.inlier_log_tol);
    LightModel model = LightModel::SunUniformSky;
    FitResult best = uni;
    std::ostringstream why;
    why.precision(4);
    if (bic_sky <= bic_uni) {
      return sky_only(
          "SkyOnly: BIC prefers no sun (" + std::to_string(bic_sky) + " <= " + std::to_string(bic_uni) + ")",
          sun, s, ex, level, t, idx);
    }
    why << "SunUniformSky: BIC " << bic_uni << " < SkyOnly " << bic_sky;
    const double spread = moment_spread(inl);
    if (cfg.allow_gradient_sky && cfg.robust_refinement) {
      if (spread < cfg.min_moment_spread) {
        why << "; gradient not fitted (sky-moment spread " << spread << " < " << cfg.min_moment_spread << ")";
      } else {
        fo.model = LightModel::SunGradientSky;
        const FitResult grad = refine_fit(fit_set, uni.params, fo);
        const double bic_grad = grad.ok ? robust_bic(candidates, grad.params, LightModel::SunGradientSky,
                                                     4 + level_params, cfg.inlier_log_tol)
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
    if (model == LightModel::SunGradientSky) inl = inliers_of(best.params, model);

    // 7. Level: line intersection (with the albedo prior as its prior) or the albedo prior.
    EstimateState st;
    st.model = model;
    st.gradient = best.params.g;
    for (int c = 0; c < 3; ++c) st.k[c] = std::exp(best.params.log_k[c]);
    std::array<double, 3> S{};
    if (use_lines) {
      for (int c = 0; c < 3; ++c) S[c] = std::exp(best.params.log_s[c]);
      why << "; level from the indirect-light lines";
    } else {
      S = albedo_prior_level(inl, best.params, model, cfg.albedo_prior);
      why << "; level from the albedo prior " << cfg.albedo_prior;
    }
    for (int c = 0; c < 3; ++c)
      if (!(S[c] > 0) || !std::isfinite(S[c]))
        return sky_only("SkyOnly: no usable level from the lit pixels", sun, s, ex, level, t, idx);
    st.sky_rel = cfg.white_balance ? white_balanced(S, st.k, s[2]) : S;

    // 8. Uncertainty and confidence.
    double rel = 0;
    for (int c = 0; c < 3; ++c) {
      const double sl = std::isfinite(best.sigma_log_k[c]) ? best.sigma_log_k[c] : k_axis.width();
      st.sigma_k[c] = st.k[c] * sl;
      rel += sl / 3;
    }
    const double enough = std::min(1.0, static_cast<double>(inl.size()) / (4.0 * cfg.min_inliers));
    st.confidence = support * enough * std::exp(-rel / 0.05);
    st.votes = votes;
    st.inliers = inlier_count(inl);
    st.reason = why.str();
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
                                           const ExposureInput& exposure) {
  return impl_->update(t, frame_index, samples, sun, exposure);
}

void IlluminationEstimator::reset() { impl_->configure(impl_->cfg); }
const EstimatorConfig& IlluminationEstimator::config() const { return impl_->cfg; }
void IlluminationEstimator::set_config(const EstimatorConfig& config) { impl_->configure(config); }

}  // namespace probeless
