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

// The BICs of the lines and of G at the fixed level on the window's
// candidates (the lines' free level costs 3 parameters).
std::array<double, 2> level_bics(const FrameContext& ctx, const Attempt& lines, const Attempt& fixed) {
  const double tol = std::max(lines.tol, fixed.tol);
  return {candidate_bic(ctx, lines.uni.params, LightModel::SunUniformSky, 6, tol),
          candidate_bic(ctx, fixed.uni.params, LightModel::SunUniformSky, 3, tol)};
}

// G's log k over its two levels, the lines' and the fixed one (docs/estimator.md,
// "Indirect light"). Trusted lines and the fixed level are averaged by their
// BIC weights. Doubtful lines have weight 0 in the mean (line_level_weight)
// but not in the variance: the level they reach, at most the share bound
// (level_bracket.hpp), is as likely as their BIC weight w says, so the
// level's variance is the bracket's second moment about the fixed level,
// w (k_bound / k_fixed - 1)^2. Lines or a fixed level that did not fit leave
// the chosen fit alone.
LogKMixture mix_levels(const FrameContext& ctx, const Attempt& ln, const Attempt& fixed, bool trusted,
                       const Attempt& chosen, std::string& note) {
  LogKMixture g{chosen.uni.params.log_k, {}};
  if (!ln.ok || !fixed.ok) return g;
  const auto [bic_lines, bic_fixed] = level_bics(ctx, ln, fixed);
  const double w = bic_weight(bic_lines, bic_fixed);
  g = mix_log_k(ln.uni.params.log_k, {}, fixed.uni.params.log_k, {},
                line_level_weight(trusted, bic_lines, bic_fixed));
  if (!trusted) {
    const auto bound = plausible_line_log_k(ln.uni.params.log_k,
                                            k_at_indirect_share(fixed.inliers, ctx.cfg.max_indirect_share));
    for (int c = 0; c < 3; ++c) g.var[c] = w * std::pow(std::expm1(bound[c] - g.mean[c]), 2);
  }
  std::ostringstream os;
  os.precision(3);
  os << "; G's level: the lines' weight " << w << " against the fixed level's";
  note += os.str();
  return g;
}

// G must earn its place: the model with G (at its levels' mean) is kept only
// when its BIC beats the ratio model's on the same samples and tolerance. A
// scene without interreflection (or whose G is wrong) fits better without it.
// This choice stays a choice: averaging k over the two (BMA with the same
// weights) moved wet-glossy-square's red k by 2-4 points and
// bright-horizon's fast green and blue by 6-8 points away from the truth
// (docs/estimator.md, "Indirect light").
void indirect_must_earn_its_place(const FrameContext& ctx, const Attempt& ratio, const LogKMixture& g,
                                  AttemptChoice& out) {
  // The ratio vote's attempt, refined now (its peak and inliers are this
  // frame's already; `ratio` is intact when G was chosen).
  Attempt plain = ratio;
  if (plain.ok) refine_attempt(ctx, plain);
  for (int c = 0; c < 3; ++c) out.log_k_shift[c] = g.mean[c] - out.chosen.uni.params.log_k[c];
  out.level_var = g.var;
  if (!plain.ok) return;
  const Attempt& with_g = out.chosen;
  const double tol = std::max(with_g.tol, plain.tol);
  const int level_params = with_g.fixed_level ? 0 : 3;
  const double bic_g =
      candidate_bic(ctx, with_g.uni.params, LightModel::SunUniformSky, 3 + level_params, tol);
  const double bic_plain = candidate_bic(ctx, plain.uni.params, LightModel::SunUniformSky, 3, tol);
  // The two fits disagree by G's correction d: as a mixture weighted by
  // their BIC evidence its spread is w (1 - w) d^2, and G, when used, is
  // itself known to indirect_rel_sigma of its size.
  const double w = bic_weight(bic_g, bic_plain);
  for (int c = 0; c < 3; ++c) {
    const double d = g.mean[c] - plain.uni.params.log_k[c];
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
    out.log_k_shift = {};
    out.level_var = {};
  } else {
    os << "; G supported (BIC " << bic_g << " with it, " << bic_plain << " without)";
    out.note += os.str();
  }
}

// The lines' level is doubtful, not G itself: G at the albedo prior's level
// (or the scene's); only without any usable fit is G dropped. Returns false
// when the ratio vote without G was chosen (nothing left to weigh).
bool choose_fixed_level(const FrameContext& ctx, const Attempt& ratio, const Attempt& fixed, double albedo,
                        const std::string& doubt, AttemptChoice& out) {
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
  out.chosen = fixed;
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

double line_level_weight(bool plausible, double bic_lines, double bic_fixed) {
  return plausible ? bic_weight(bic_lines, bic_fixed) : 0.0;
}

LogKMixture mix_log_k(const std::array<double, 3>& a, const std::array<double, 3>& var_a,
                      const std::array<double, 3>& b, const std::array<double, 3>& var_b, double w) {
  w = std::clamp(w, 0.0, 1.0);
  LogKMixture m;
  for (std::size_t c = 0; c < 3; ++c) {
    const double d = a[c] - b[c];
    m.mean[c] = b[c] + w * d;
    m.var[c] = w * var_a[c] + (1 - w) * var_b[c] + w * (1 - w) * d * d;
  }
  return m;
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
  double S[3], k[3];  // the same for every sample
  for (int c = 0; c < 3; ++c) S[c] = std::exp(p.log_s[c]), k[c] = std::exp(p.log_k[c]);
  for (const Sample* x : ln.inliers) {
    if (!x->has_indirect) continue;
    double al = 0;
    for (int c = 0; c < 3; ++c) {
      share[static_cast<std::size_t>(c)].push_back(x->g_shadow[c] / (S[c] * x->v_shadow + x->g_shadow[c]));
      al += std::numbers::pi * x->p_lit[c] / (S[c] * (x->v_lit + x->cos_sun * k[c]) + x->g_lit[c]) / 3;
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

// The larger of the bracket and the albedo's spread (see attempt_choice.hpp).
void add_albedo_spread(const EstimatorConfig& cfg, AttemptChoice& out) {
  const Attempt& a = out.chosen;
  if (!a.ok || !a.lines || !a.fixed_level) return;
  const auto k0 = k_without_indirect(a.inliers);
  std::array<double, 3> shift{};
  for (int c = 0; c < 3; ++c) {
    const double log_k = a.uni.params.log_k[c] + out.log_k_shift[c];  // the published mean's
    shift[c] = k0[c] > 0 ? log_k - std::log(k0[c]) : 0.0;
  }
  const auto var = albedo_level_var(shift, cfg.albedo_log_sigma);
  bool used = false;
  for (int c = 0; c < 3; ++c) {
    used = used || var[c] > out.level_var[c];
    out.level_var[c] = std::max(out.level_var[c], var[c]);
  }
  if (used) out.note += "; G's level known to the albedo's spread";
}

// The ratio attempt is refined only when it is the one used (or weighed).
// G at the fixed level is fitted also beside trusted lines: the two levels
// are weighed in every frame, so that k moves smoothly as the lines' evidence
// crosses the doubt checks.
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
  const double albedo = scene.at(ctx.t, ctx.cfg);
  const Attempt fixed = fixed_level_attempt(ctx, ratio, albedo);
  if (doubt.empty()) {
    out.chosen = ln;
    scene.have = true;  // the scene's albedo, as trusted lines measure it
    scene.value = implied_albedo;
    scene.t = ctx.t;
  } else if (!choose_fixed_level(ctx, ratio, fixed, albedo, doubt, out)) {
    return out;
  }
  if (!out.chosen.ok) return out;
  const LogKMixture g = mix_levels(ctx, ln, fixed, doubt.empty(), out.chosen, out.note);
  indirect_must_earn_its_place(ctx, ratio, g, out);
  add_albedo_spread(ctx.cfg, out);
  return out;
}

}  // namespace probeless::estimate_detail
