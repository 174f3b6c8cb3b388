// Steps 4-6 of a frame's estimate: which vote explains the window -- the
// ratio vote (G ignored), the line vote (G with a free level) or G at a fixed
// level -- and, when G is used, whether it earns its place against the ratio
// model by BIC (docs/estimator.md, "Indirect light").
#pragma once

#include "attempt.hpp"

#include <array>
#include <string>

namespace probeless::estimate_detail {

// The median lit albedo implied by the last trusted line fit: the level prior
// of frames whose own lines are doubtful, for at most scene_albedo_hold_s.
struct SceneAlbedo {
  bool have = false;
  double value = 0;
  TimePoint t;
  // The geometric mean of the prior and the scene's while that is fresh, else the prior.
  double at(TimePoint now, const EstimatorConfig& cfg) const;
};

// G's log k is not one level's but the mean of the lines' and the fixed
// level's fits, weighted by their BIC evidence (Bayesian model averaging;
// docs/estimator.md, "Indirect light"): a level's weight moves smoothly with
// the evidence, where a choice of one level made k jump by their difference.
// The fit kept (`chosen`) gives the inliers, the level and the sky model.
struct AttemptChoice {
  Attempt chosen;
  std::string note;                      // appended to the reason
  std::array<double, 3> log_k_shift{};   // the levels' mean log k minus chosen's
  std::array<double, 3> indirect_var{};  // variance of log k from G (see docs)
  std::array<double, 3> level_var{};     // variance of log k from G's level (mix_levels)
};

// Weight of model a in the two-model mixture exp(-BIC / 2) of a and b.
double bic_weight(double bic_a, double bic_b);

// Mean and variance of log k of the two-model mixture with weight w of a:
// mean = w a + (1 - w) b, var = w var_a + (1 - w) var_b + w (1 - w) (a - b)^2.
struct LogKMixture {
  std::array<double, 3> mean{};
  std::array<double, 3> var{};
};
LogKMixture mix_log_k(const std::array<double, 3>& a, const std::array<double, 3>& var_a,
                      const std::array<double, 3>& b, const std::array<double, 3>& var_b, double w);

// The lines' weight in the mean of G's level mixture against the fixed level:
// their BIC weight, 0 when indirect_doubt finds them implausible (a hard gate:
// no ground has such a fit, however well it explains the window).
double line_level_weight(bool plausible, double bic_lines, double bic_fixed);

// Why G looks unreliable for the line attempt (empty: it looks fine).
// implied_albedo: the median lit albedo the line solution implies (NaN when
// not computed).
std::string indirect_doubt(const EstimatorConfig& cfg, const Attempt& ln, const Attempt& ratio,
                           double& implied_albedo);

// A fixed level rests on an albedo known to a factor (albedo_log_sigma), and
// k moves with it by G's share of k, as the chosen fit's inliers measure it
// against the ratio model (level_bracket.hpp, albedo_level_var). The level's
// bracket (mix_levels) and this spread describe one uncertainty, G's level:
// the bracket what the lines' evidence says of it, the albedo's spread what
// is known without them. So level_var becomes the larger of the two per
// channel, nothing counted twice where the lines bracket the level widely.
// Published only, like the bracket (not in the sun test or the filter's
// change gate). Nothing changes unless `chosen` is a fixed-level fit with G.
void add_albedo_spread(const EstimatorConfig& cfg, AttemptChoice& out);

// The chosen attempt of this frame; updates `scene` when the lines are trusted.
AttemptChoice choose_attempt(const FrameContext& ctx, bool have_lines, SceneAlbedo& scene);

}  // namespace probeless::estimate_detail
