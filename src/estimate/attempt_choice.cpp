// The choice between the ratio vote, the lines and G at a fixed level (see attempt_choice.hpp).
#include "attempt_choice.hpp"

#include "level_bracket.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace probeless::estimate_detail {
namespace {

double median_of(std::vector<double>& v) {
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// G's level bracket when the lines' own level is doubtful (level_bracket.hpp):
// the lines' BIC weight against the fixed level on the window's candidates
// (their free level costs 3 parameters). Only the published uncertainty
// carries it: the sun test asks whether the shadows are a sun, which either
// level answers, and the filter's change gate must still see a cloud (with
// it, agc-gusty's cloud step was not followed).
std::array<double, 3> bracket_var(const FrameContext& ctx, const Attempt& lines, const Attempt& fixed) {
  const double tol = std::max(lines.tol, fixed.tol);
  const double bic_lines =
      robust_bic(ctx.candidates, lines.uni.params, LightModel::SunUniformSky, 6, tol, ctx.eff);
  const double bic_fixed =
      robust_bic(ctx.candidates, fixed.uni.params, LightModel::SunUniformSky, 3, tol, ctx.eff);
  const auto cap = k_at_indirect_share(fixed.inliers, ctx.cfg.max_indirect_share);
  return level_bracket_var(lines.uni.params.log_k, fixed.uni.params.log_k, cap,
                           bic_weight(bic_lines, bic_fixed));
}

// G must earn its place: the model with G (and its level) is kept only when
// its BIC beats the ratio model's on the same samples and tolerance. A scene
// without interreflection (or whose G is wrong) fits better without it.
void indirect_must_earn_its_place(const FrameContext& ctx, const Attempt& ratio, AttemptChoice& out) {
  // The ratio vote's attempt, refined now (its peak and inliers are this
  // frame's already; `ratio` is intact when G was chosen).
  Attempt plain = ratio;
  if (plain.ok) refine_attempt(ctx, plain);
  if (!plain.ok) return;
  const Attempt& with_g = out.chosen;
  const double tol = std::max(with_g.tol, plain.tol);
  const int level_params = with_g.fixed_level ? 0 : 3;
  const double bic_g = robust_bic(ctx.candidates, with_g.uni.params, LightModel::SunUniformSky,
                                  3 + level_params, tol, ctx.eff);
  const double bic_plain =
      robust_bic(ctx.candidates, plain.uni.params, LightModel::SunUniformSky, 3, tol, ctx.eff);
  // The two fits disagree by G's correction d: as a mixture weighted by
  // their BIC evidence its spread is w (1 - w) d^2, and G, when used, is
  // itself known to indirect_rel_sigma of its size.
  const double w = bic_weight(bic_g, bic_plain);
  for (int c = 0; c < 3; ++c) {
    const double d = with_g.uni.params.log_k[c] - plain.uni.params.log_k[c];
    out.indirect_var[c] = w * (1 - w) * d * d;
    if (bic_g < bic_plain) out.indirect_var[c] += std::pow(ctx.cfg.indirect_rel_sigma * d, 2);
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

// The lines' level is doubtful, not G itself: G at the albedo prior's level
// (or the scene's); only without any usable fit is G dropped. Returns false
// when the ratio vote without G was chosen (nothing left to weigh).
bool choose_fixed_level(const FrameContext& ctx, const Attempt& ratio, const Attempt& ln,
                        const std::string& doubt, const SceneAlbedo& scene, AttemptChoice& out) {
  const double albedo = scene.at(ctx.t, ctx.cfg);
  Attempt fixed = fixed_level_attempt(ctx, ratio, albedo);
  if (fixed.ok && ln.ok) out.level_var = bracket_var(ctx, ln, fixed);
  if (!fixed.ok) {
    out.note = "; indirect light unreliable (" + doubt + "): ratio vote without G";
    out.chosen = ratio;
    if (out.chosen.ok) refine_attempt(ctx, out.chosen);
    return false;
  }
  std::ostringstream os;
  os.precision(3);
  os << "; line level doubtful (" << doubt << "): G at the level of albedo " << albedo
     << (albedo == ctx.cfg.albedo_prior ? " (the prior)" : " (the scene's, from trusted lines)");
  out.note = os.str();
  out.chosen = std::move(fixed);
  return true;
}

}  // namespace

double SceneAlbedo::at(TimePoint now, const EstimatorConfig& cfg) const {
  if (have && std::isfinite(value) && value > 0 && seconds_between(t, now) <= cfg.scene_albedo_hold_s)
    return std::exp(0.5 * (std::log(value) + std::log(cfg.albedo_prior)));
  return cfg.albedo_prior;
}

double bic_weight(double bic_a, double bic_b) {
  return 1.0 / (1.0 + std::exp(std::clamp(0.5 * (bic_a - bic_b), -50.0, 50.0)));
}

// Per channel: one channel's level can run away on its own (its k with it),
// so G's share of the shadowed light is checked per channel; the implied lit
// albedo must be one a ground can have.
std::string indirect_doubt(const EstimatorConfig& cfg, const Attempt& ln, const Attempt& ratio,
                           double& implied_albedo) {
  implied_albedo = NAN;
  std::ostringstream os;
  os.precision(3);
  if (!ln.ok) return "its vote has no consistent peak (" + ln.why + ")";
  if (ratio.ok && ln.support < cfg.min_line_support_ratio * ratio.support) {
    os << "its fit keeps support " << ln.support << " against " << ratio.support << " without G";
    return os.str();
  }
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
  const double m_albedo = median_of(albedo);
  implied_albedo = m_albedo;
  static const char* const kChannel[] = {"red", "green", "blue"};
  for (int c = 0; c < 3; ++c) {
    const double m_share = median_of(share[static_cast<std::size_t>(c)]);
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

// The ratio attempt is refined only when it is the one used (or weighed).
AttemptChoice choose_attempt(const FrameContext& ctx, bool have_lines, SceneAlbedo& scene) {
  AttemptChoice out;
  Attempt ratio = vote_attempt(ctx, false, !have_lines);
  if (!have_lines) {
    out.chosen = std::move(ratio);
    return out;
  }
  Attempt ln = vote_attempt(ctx, true);
  double implied_albedo = NAN;
  const std::string doubt = indirect_doubt(ctx.cfg, ln, ratio, implied_albedo);
  if (doubt.empty()) {
    out.chosen = std::move(ln);
    scene.have = true;  // the scene's albedo, as trusted lines measure it
    scene.value = implied_albedo;
    scene.t = ctx.t;
  } else if (!choose_fixed_level(ctx, ratio, ln, doubt, scene, out)) {
    return out;
  }
  if (out.chosen.ok) indirect_must_earn_its_place(ctx, ratio, out);
  return out;
}

}  // namespace probeless::estimate_detail
