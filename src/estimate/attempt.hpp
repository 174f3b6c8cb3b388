// One way of explaining the window's evidence: the peak of one vote (the ratio
// vote ignoring G, or the line vote using it), its inliers and the refined
// uniform-sky fit; and G held at an albedo's fixed level when the lines' own
// level is doubtful (docs/estimator.md, steps 4-6).
#pragma once

#include "frame_context.hpp"

#include <string>
#include <vector>

namespace probeless::estimate_detail {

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

// Every `stride`-th element so that at most `limit` remain, deterministic.
void stride_subsample(const std::vector<const Sample*>& v, int limit, std::vector<const Sample*>& out);
// Sum of the samples' temporal weights.
double weight_of(const std::vector<const Sample*>& v);

// The inlier tolerance around p: inlier_log_tol, widened to
// inlier_spread_factor x the data's own spread (median worst-channel residual
// of the candidates within twice the largest tolerance), at most max_inlier_log_tol.
double spread_tolerance(const FrameContext& ctx, const ModelParams& p);
// The candidates whose worst-channel residual under (p, m) is within tol.
// The residuals of the candidates under each fit are computed once per frame
// (ctx.buffers.residuals).
std::vector<const Sample*> inliers_of(const FrameContext& ctx, const ModelParams& p, LightModel m,
                                      double tol);
// robust_bic of the candidates under (p, m), samples counted as cells (ctx.eff).
double candidate_bic(const FrameContext& ctx, const ModelParams& p, LightModel m, int free_params,
                     double tol);
// Options for refining around `around` over `inliers`, strided into
// ctx.buffers.fit_set (the refinement's samples).
FitOptions fit_options(const FrameContext& ctx, const std::vector<const Sample*>& inliers,
                       const ModelParams& around, bool lines, bool fixed_level);

// Peak, inliers and (with `refine`) the refined uniform fit of one vote.
Attempt vote_attempt(const FrameContext& ctx, bool lines, bool refine = true);
// Refines a.uni from a.peak (warm-started from ctx.previous when near) and
// re-selects its inliers. uncertainty = false: an intermediate fit whose sigma is never used.
void refine_attempt(const FrameContext& ctx, Attempt& a, bool uncertainty = true);

// The albedo-prior level (log S per channel) of the samples at params p with
// G, white-balanced when configured; NaN where it is undefined.
std::array<double, 3> prior_log_level(const FrameContext& ctx, const std::vector<const Sample*>& samples,
                                      const ModelParams& p, double albedo);
// G at the level of `albedo`, held fixed in each fit, from the ratio vote's
// peak and its inliers (level and k iterated to their fixed point).
Attempt fixed_level_attempt(const FrameContext& ctx, const Attempt& ratio, double albedo);

}  // namespace probeless::estimate_detail
