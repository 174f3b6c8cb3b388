// Sun or no sun, uniform or gradient sky (see sky_fit.hpp).
#include "sky_fit.hpp"

#include "attempt_choice.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace probeless::estimate_detail {
namespace {

// A circumsolar sky is brighter around the sun than on average: h > 0 by
// kCircumsolarSigmas of its uncertainty. A fitted h < 0 says the shadow lost
// less light than the occlusion H predicts, which no sky does: the occluder
// hides less sky than the gathered V_lit - V_shadow (h is -0.1..-0.8 on every
// public scene and on a synthetic uniform sky with a black occluder), or it
// sends light of its own. That is a property of the occlusion estimate, not
// of the sky, and is not published as a sky model.
constexpr double kCircumsolarSigmas = 2.0;

bool is_brightening(const FitResult& f) {
  return std::isfinite(f.sigma_h) && f.params.h - kCircumsolarSigmas * f.sigma_h > 0;
}

// One non-uniform sky fit and its BIC; bic infinite when it did not converge
// or (with h) is no brightening.
struct GradientFit {
  FitResult fit;
  double bic = INFINITY;
  int terms = 0;           // sky parameters fitted (g and/or h)
  bool darkening = false;  // h fitted, and not a brightening
  bool step_only = false;  // h judged by circumsolar_step alone, not fitted
};

// Fitted from the uniform solution (g and h from the last fit when it had the
// same kind of vote): each sky term adds one parameter to the uniform model.
// With h, the sign is judged first, by one Gauss-Newton step from the uniform
// solution at h = 0 (circumsolar_step), and only when that step brightens by
// the fit without the cluster-robust sigma (a pass over the samples): an
// h <= 0 cannot be a brightening whatever its sigma.
//
// Why the step's sign suffices: at the uniform solution the cost's slope in
// the other parameters is (nearly) zero, so the step's h is the minimum of
// the cost's quadratic model along h with log k (and log S) following, and
// its sign is that of the profile cost's descent at h = 0 (the score test).
// With a profile unimodal in h (the log ratio is smooth in h, and the Cauchy
// weights of inliers are near 1), a step that does not brighten means a
// minimum at h <= 0, which the fit would reject. The step is also the more
// cautious of the two: the fitted h is 1.2-4x the step's, of the same sign,
// on every courtyard-demo frame (step -0.02..-0.44, fit -0.06..-0.68), so
// the step errs towards fitting.
GradientFit fit_nonuniform(const FrameContext& ctx, const Attempt& chosen, int level_params, bool gradient,
                           bool circumsolar) {
  const FitResult& uni = chosen.uni;
  FitOptions fo = fit_options(ctx, chosen.inliers, uni.params, chosen.lines, chosen.fixed_level);
  fo.model = LightModel::SunGradientSky;  // fit_set: the inliers, strided by fit_options
  fo.fit_gradient = gradient;
  fo.fit_circumsolar = circumsolar;
  ModelParams init = uni.params;
  if (ctx.previous.have && ctx.previous.params.indirect == chosen.lines) {
    if (gradient) init.g = std::clamp(ctx.previous.params.g, -3.0, 1.5);
    if (circumsolar) init.h = std::clamp(ctx.previous.params.h, -1.0, 4.0);
  }
  if (chosen.fixed_level) init.log_s = uni.params.log_s;
  GradientFit out;
  out.terms = (gradient ? 1 : 0) + (circumsolar ? 1 : 0);
  if (circumsolar) {
    const CircumsolarStep step = circumsolar_step(ctx.buffers.fit_set, uni.params, fo);
    if (step.ok && !(step.h > 0)) {
      out.fit.ok = true;
      out.fit.params = uni.params;
      out.fit.params.h = step.h;
      out.fit.sigma_h = step.sigma_h;
      out.darkening = out.step_only = true;
      return out;
    }
    fo.uncertainty = false;
    out.fit = refine_fit(ctx.buffers.fit_set, init, fo);
    if (!out.fit.ok) return out;
    out.darkening = !(out.fit.params.h > 0);
    if (out.darkening) return out;
    fo.uncertainty = true;
    init = out.fit.params;
  }
  out.fit = refine_fit(ctx.buffers.fit_set, init, fo);
  if (!out.fit.ok) return out;
  if (circumsolar && !is_brightening(out.fit)) {
    out.darkening = true;
    return out;
  }
  out.bic = candidate_bic(ctx, out.fit.params, LightModel::SunGradientSky, 3 + out.terms + level_params,
                          chosen.tol);
  return out;
}

// The best by BIC of the non-uniform skies the data can identify: the
// elevation gradient g (when the sky moments vary), the circumsolar excess h
// (when the occluder hides sky from the shadows), or both -- both only when h
// alone is a brightening (each fit is a refinement over the inliers).
GradientFit best_nonuniform(const FrameContext& ctx, const Attempt& chosen, int level_params,
                            bool gradient_identifiable, bool halo_identifiable, std::ostringstream& why) {
  GradientFit best;
  bool said = false;
  const auto consider = [&](bool g, bool h) {
    GradientFit f = fit_nonuniform(ctx, chosen, level_params, g, h);
    if (!f.fit.ok) return false;
    if (f.darkening) {
      if (!said) {
        why << "; circumsolar h = " << f.fit.params.h;
        if (std::isfinite(f.fit.sigma_h)) why << " +- " << f.fit.sigma_h;
        why << (f.step_only ? " (one step from the uniform sky, not fitted)" : "") << " is no brightening";
      }
      said = true;
      return false;
    }
    if (f.bic < best.bic) best = f;
    return true;
  };
  if (gradient_identifiable) consider(true, false);
  const bool halo = halo_identifiable && consider(false, true);
  if (gradient_identifiable && halo) consider(true, true);
  return best;
}

}  // namespace

namespace {

// Standard deviation of a regressor's values: 0 with fewer than 8 (a term
// whose regressor barely varies is not identifiable).
class Spread {
 public:
  void add(double x) { sum_ += x, sum2_ += x * x, n_ += 1; }
  double std_dev() const {
    if (n_ < 8) return 0;
    const double mean = sum_ / n_;
    return std::sqrt(std::max(0.0, sum2_ / n_ - mean * mean));
  }

 private:
  double sum_ = 0, sum2_ = 0, n_ = 0;
};

}  // namespace

double moment_spread(const std::vector<const Sample*>& s) {
  Spread spread;
  for (const Sample* p : s)
    if (p->has_moment)
      for (double x : {p->m_shadow / p->v_shadow, p->m_lit / p->v_lit}) spread.add(x);
  return spread.std_dev();
}

double hidden_sky_spread(const std::vector<const Sample*>& s) {
  Spread spread;
  for (const Sample* p : s) spread.add(hidden_sky(*p));
  return spread.std_dev();
}

// No sun when its BIC is not worse than the sun's; the gradient is fitted
// when the sky moments vary, and published only once sky_choice agrees.
SkyFit choose_sky(const FrameContext& ctx, const Attempt& chosen, SkyModelChoice& choice) {
  const EstimatorConfig& cfg = ctx.cfg;
  SkyFit out;
  const FitResult& uni = chosen.uni;
  const double tol = chosen.tol;
  const int level_params = chosen.lines && !chosen.fixed_level ? 3 : 0;
  const double bic_sky = candidate_bic(ctx, uni.params, LightModel::SkyOnly, 0, tol);
  const double bic_uni = candidate_bic(ctx, uni.params, LightModel::SunUniformSky, 3 + level_params, tol);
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
  GradientFit grad;
  const double spread = moment_spread(chosen.inliers);
  const double hidden = hidden_sky_spread(chosen.inliers);
  const bool may_fit = cfg.allow_gradient_sky && cfg.robust_refinement;
  const bool g_ok = spread >= cfg.min_moment_spread, h_ok = hidden >= cfg.min_hidden_sky_spread;
  if (may_fit && !g_ok)
    why << "; gradient not fitted (sky-moment spread " << spread << " < " << cfg.min_moment_spread << ")";
  if (may_fit && !h_ok)
    why << "; circumsolar term not fitted (hidden-sky spread " << hidden << " < " << cfg.min_hidden_sky_spread
        << ")";
  if (may_fit && (g_ok || h_ok)) {
    grad = best_nonuniform(ctx, chosen, level_params, g_ok, h_ok, why);
    if (grad.fit.ok && std::isfinite(grad.bic)) {
      bic_difference = bic_uni - grad.bic;
      // The two sky models as a mixture weighted by their BIC evidence: its
      // spread w (1 - w) (log k_grad - log k_uni)^2 is the part of k's
      // uncertainty that the choice between them carries.
      const double w = bic_weight(grad.bic, bic_uni);
      for (int c = 0; c < 3; ++c) {
        const double d = grad.fit.params.log_k[c] - uni.params.log_k[c];
        out.model_var[c] = w * (1 - w) * d * d;
      }
    }
  }
  // The published sky changes only on evidence that persists over frames.
  const LightModel sky = choice.decide(bic_difference, cfg.bic_margin, cfg.model_switch_frames);
  if (sky == LightModel::SunGradientSky && std::isfinite(bic_difference)) {
    out.model = LightModel::SunGradientSky;
    out.best = grad.fit;
    why.str("");
    why << "SunGradientSky: BIC " << grad.bic << " vs SunUniformSky " << bic_uni << " < SkyOnly " << bic_sky
        << " (g = " << grad.fit.params.g << ", circumsolar h = " << grad.fit.params.h << ")";
  } else if (std::isfinite(bic_difference)) {
    why << "; non-uniform sky "
        << (bic_difference > cfg.bic_margin ? "not yet supported over " : "not supported, ")
        << cfg.model_switch_frames << " frames (BIC " << grad.bic << ", g = " << grad.fit.params.g
        << ", h = " << grad.fit.params.h << ")";
  }
  out.why = why.str();
  return out;
}

}  // namespace probeless::estimate_detail
