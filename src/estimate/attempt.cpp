// Vote attempts and their refinement (see attempt.hpp).
#include "attempt.hpp"

#include "level.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace probeless::estimate_detail {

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

// A noisy but clear sun gives a broad peak whose samples all lie within a few
// spreads; the fixed tolerance would call most of them outliers.
double spread_tolerance(const FrameContext& ctx, const ModelParams& p) {
  const EstimatorConfig& cfg = ctx.cfg;
  std::vector<double>& spread = ctx.buffers.spread;
  spread.clear();
  const double wide = 2 * cfg.max_inlier_log_tol;
  for (const double e : ctx.buffers.residuals.of(ctx.candidates, p, LightModel::SunUniformSky).worst)
    if (e <= wide) spread.push_back(e);
  if (spread.size() < static_cast<std::size_t>(cfg.min_inliers)) return cfg.inlier_log_tol;
  auto mid = spread.begin() + static_cast<std::ptrdiff_t>(spread.size() / 2);
  std::nth_element(spread.begin(), mid, spread.end());
  return std::clamp(cfg.inlier_spread_factor * *mid, cfg.inlier_log_tol, cfg.max_inlier_log_tol);
}

std::vector<const Sample*> inliers_of(const FrameContext& ctx, const ModelParams& p, LightModel m,
                                      double tol) {
  std::vector<const Sample*> out;
  out.reserve(ctx.candidates.size());
  const std::vector<double>& worst = ctx.buffers.residuals.of(ctx.candidates, p, m).worst;
  for (std::size_t i = 0; i < worst.size(); ++i)
    if (worst[i] <= tol) out.push_back(ctx.candidates[i]);
  return out;
}

double candidate_bic(const FrameContext& ctx, const ModelParams& p, LightModel m, int free_params,
                     double tol) {
  return robust_bic(ctx.candidates, ctx.buffers.residuals.of(ctx.candidates, p, m).residuals, free_params,
                    tol, ctx.eff);
}

// The level is free with lines, held at `around`'s with a fixed level; a free
// level's prior is the albedo-prior level of fit_set (around's own where that
// is undefined), so lines that do not intersect well stay near the prior.
FitOptions fit_options(const FrameContext& ctx, const std::vector<const Sample*>& inliers,
                       const ModelParams& around, bool lines, bool fixed_level) {
  const EstimatorConfig& cfg = ctx.cfg;
  FitOptions fo;
  fo.robust = true;
  fo.loss_scale = cfg.loss_scale;
  fo.max_iterations = cfg.refine_max_iterations;
  fo.fit_level = lines && !fixed_level;
  fo.level_prior_sigma = cfg.level_prior_sigma;
  stride_subsample(inliers, cfg.refine_max_samples, ctx.buffers.fit_set);
  if (fixed_level) {
    fo.log_s_prior = around.log_s;
    return fo;
  }
  if (!fo.fit_level) return fo;  // the ratio model: no level, its prior is never read
  const auto prior =
      albedo_prior_level(ctx.buffers.fit_set, around, LightModel::SunUniformSky, cfg.albedo_prior);
  for (int c = 0; c < 3; ++c)
    fo.log_s_prior[c] = std::isfinite(prior[c]) ? std::log(prior[c]) : around.log_s[c];
  return fo;
}

// The vote's peak per channel fixes k (and, for lines, S) to a bin; its
// inliers must be many enough and carry enough of the window's weight to
// call it the window's sun.
Attempt vote_attempt(const FrameContext& ctx, bool lines, bool refine) {
  const EstimatorConfig& cfg = ctx.cfg;
  const EvidenceWindow& w = ctx.window;
  Attempt a;
  a.lines = lines;
  a.peak.indirect = lines;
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
  a.tol = spread_tolerance(ctx, a.peak);
  a.inliers = inliers_of(ctx, a.peak, LightModel::SunUniformSky, a.tol);
  a.support = weight_of(a.inliers) / std::max(1e-12, weight_of(ctx.candidates));
  if (static_cast<int>(a.inliers.size()) < cfg.min_inliers || a.support < cfg.min_support) {
    std::ostringstream os;
    os << a.inliers.size() << " of " << ctx.candidates.size() << " samples support the strongest peak";
    a.why = os.str();
    return a;
  }
  a.uni.params = a.peak;
  if (!lines) a.uni.params.log_s = {0, 0, 0};
  a.ok = true;
  if (refine) refine_attempt(ctx, a);
  return a;
}

// The peak is only bin-accurate: the robust fit moves it, and its inliers are
// taken again around the refined solution.
void refine_attempt(const FrameContext& ctx, Attempt& a, bool uncertainty) {
  const EstimatorConfig& cfg = ctx.cfg;
  const bool lines = a.lines;
  FitOptions fo = fit_options(ctx, a.inliers, a.peak, lines, a.fixed_level);
  fo.uncertainty = uncertainty;
  if (cfg.robust_refinement) {
    // Warm start: the last solution when this vote's peak is where that solution was.
    ModelParams init = a.uni.params;
    const PreviousFit& last = ctx.previous;
    if (last.have && last.params.indirect == lines && !a.fixed_level) {
      bool near = true;
      for (int c = 0; c < 3; ++c) near = near && std::abs(last.params.log_k[c] - init.log_k[c]) < 0.1;
      if (near) init.log_k = last.params.log_k, init.log_s = lines ? last.params.log_s : init.log_s;
    }
    fo.model = LightModel::SunUniformSky;
    const FitResult r = refine_fit(ctx.buffers.fit_set, init, fo);
    if (r.ok) a.uni = r;
    a.inliers = inliers_of(ctx, a.uni.params, LightModel::SunUniformSky, a.tol);
    a.support = weight_of(a.inliers) / std::max(1e-12, weight_of(ctx.candidates));
  }
  a.ok = static_cast<int>(a.inliers.size()) >= cfg.min_inliers;
  if (!a.ok) a.why = "the refined fit keeps too few inliers";
}

std::array<double, 3> prior_log_level(const FrameContext& ctx, const std::vector<const Sample*>& samples,
                                      const ModelParams& p, double albedo) {
  const EstimatorConfig& cfg = ctx.cfg;
  std::vector<const Sample*>& fit_set = ctx.buffers.fit_set;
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
    prior = white_balanced(prior, k, ctx.sun_z);
  }
  std::array<double, 3> out{};
  for (int c = 0; c < 3; ++c) out[c] = std::isfinite(prior[c]) && prior[c] > 0 ? std::log(prior[c]) : NAN;
  return out;
}

// The prior's level S = median (pi P_lit / albedo - G_lit) / (V + (n.s) k)
// depends on k, and k with G depends on S, so the two are iterated to their
// fixed point (kFixedLevelRounds rounds; each moves k by the interreflected
// share's change, tens of percent at first, within the robust fit's basin).
constexpr int kFixedLevelRounds = 4;

Attempt fixed_level_attempt(const FrameContext& ctx, const Attempt& ratio, double albedo) {
  const EstimatorConfig& cfg = ctx.cfg;
  Attempt a;
  a.lines = true;
  a.fixed_level = true;
  a.peak = ratio.peak;
  a.peak.indirect = true;
  a.tol = std::max(ratio.tol, cfg.inlier_log_tol);
  a.inliers = inliers_of(ctx, ratio.peak, LightModel::SunUniformSky, a.tol);
  if (static_cast<int>(a.inliers.size()) < cfg.min_inliers) {
    a.why = "too few samples near the ratio vote's peak";
    return a;
  }
  a.uni.params = a.peak;
  for (int round = 0; round < kFixedLevelRounds; ++round) {
    const auto log_s = prior_log_level(ctx, a.inliers, a.uni.params, albedo);
    if (!(std::isfinite(log_s[0]) && std::isfinite(log_s[1]) && std::isfinite(log_s[2]))) {
      a.why = "no albedo-prior level from the lit pixels";
      return a;
    }
    a.peak.log_s = a.uni.params.log_s = log_s;
    a.peak.log_k = a.uni.params.log_k;
    if (!cfg.robust_refinement) break;  // the peak's k at the prior's level
    refine_attempt(ctx, a, round == kFixedLevelRounds - 1);
  }
  a.tol = spread_tolerance(ctx, a.uni.params);
  a.inliers = inliers_of(ctx, a.uni.params, LightModel::SunUniformSky, a.tol);
  a.support = weight_of(a.inliers) / std::max(1e-12, weight_of(ctx.candidates));
  a.ok = static_cast<int>(a.inliers.size()) >= cfg.min_inliers && a.support >= cfg.min_support;
  if (!a.ok) a.why = "the fixed-level fit with G keeps too few inliers";
  return a;
}

}  // namespace probeless::estimate_detail
