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

struct AttemptChoice {
  Attempt chosen;
  std::string note;                      // appended to the reason
  std::array<double, 3> indirect_var{};  // variance of log k from G (see docs)
  std::array<double, 3> level_var{};     // k's squared relative sigma from G's doubtful level (bracket_var)
};

// Weight of model a in the two-model mixture exp(-BIC / 2) of a and b.
double bic_weight(double bic_a, double bic_b);

// Why G looks unreliable for the line attempt (empty: it looks fine).
// implied_albedo: the median lit albedo the line solution implies (NaN when
// not computed).
std::string indirect_doubt(const EstimatorConfig& cfg, const Attempt& ln, const Attempt& ratio,
                           double& implied_albedo);

// The chosen attempt of this frame; updates `scene` when the lines are trusted.
AttemptChoice choose_attempt(const FrameContext& ctx, bool have_lines, SceneAlbedo& scene);

}  // namespace probeless::estimate_detail
