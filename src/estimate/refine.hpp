// Robust refinement of a vote peak, and the residuals model selection compares.
//
// Residual per inlier sample and channel: e = log(P_shadow / P_sun) - log r_pred
// (sample_model.hpp). The log ratio is albedo- and exposure-free, its noise is
// roughly the relative pixel noise of the two pixels, and it treats r -> 0 and
// r -> 1 symmetrically; a Cauchy loss of scale `loss_scale` bounds the pull of
// remaining outliers. Parameters: log k per channel (always), log S per channel
// (only with indirect light, plus a Gaussian prior on log S around the
// albedo-prior level of sigma `level_prior_sigma` so a data set whose lines do
// not intersect well stays at the prior), and for SunGradientSky the sky
// gradient g (bounded to [-3, 1.5] where the sky radiance stays >= 0) and/or
// the circumsolar excess h of the sky hidden from the shadow (bounded to
// [-1, 4]: at -1 the occluder would hide no light).
//
// Solver: Levenberg-Marquardt on at most 7 parameters with iteratively
// re-weighted normal equations (Cauchy weight 1 / (1 + e^2 / scale^2) times the
// temporal weight), analytic derivatives (sample_terms.hpp). The problem is
// tiny and dense, so a 7x7 system per iteration replaces a general solver:
// a few hundred samples take tens of microseconds.
// Uncertainty: the pseudo-inverse of the re-weighted normal matrix at the
// solution (near-zero eigenvalues dropped: rank deficiency, e.g. a single
// normal direction), scaled by the residual variance sum(w e^2) / (n - p) of
// the inliers, since the residuals are not pre-whitened; then cluster-robust:
// neighbouring samples share their V_sky, normal and G errors, so the scores
// are summed per image cell before their scatter is taken (the sandwich
// H^-1 B H^-1, B = sum over cells of g g^T), which is the precision the data
// supports when the effective sample count is the number of cells, not pixels.
#pragma once

#include "sample_model.hpp"

#include <vector>

namespace probeless::estimate_detail {

struct ModelParams {
  std::array<double, 3> log_k{};
  std::array<double, 3> log_s{};  // relative level; only meaningful with indirect light
  double g = 0;
  double h = 0;          // circumsolar excess of the hidden sky (sample_terms.hpp)
  bool indirect = true;  // false: G is ignored (the ratio model), the level cancels
};

struct FitOptions {
  LightModel model = LightModel::SunUniformSky;
  // SunGradientSky's sky terms: the elevation gradient g and/or the
  // circumsolar excess h (a term not fitted stays 0).
  bool fit_gradient = true, fit_circumsolar = false;
  bool fit_level = false;  // free log S (needs indirect light)
  bool robust = true;
  double loss_scale = 0.05;
  std::array<double, 3> log_s_prior{};
  double level_prior_sigma = 1.0;
  // Steps at most; the fit stops earlier where a step moves no parameter by
  // 1e-5 or lowers the cost by a relative 1e-9 (FitResult::converged).
  int max_iterations = 20;
  // false: the parameters only (sigmas NaN) -- for intermediate fits whose
  // uncertainty is never used; the cluster-robust scores cost a pass over
  // the samples.
  bool uncertainty = true;
};

struct FitResult {
  bool ok = false;
  ModelParams params;
  // Cluster-robust: samples of one image cell (Sample::cell) count as one
  // measurement (the sandwich estimator over cells, never below the
  // independent-sample figure, sigma_log_k_iid).
  std::array<double, 3> sigma_log_k{NAN, NAN, NAN};
  std::array<double, 3> sigma_log_k_iid{NAN, NAN, NAN};
  int clusters = 0;  // distinct cells among the fitted samples
  std::array<double, 3> sigma_log_s{NAN, NAN, NAN};
  double sigma_g = NAN, sigma_h = NAN;
  // Iterations taken (accepted and rejected trial steps), and whether the
  // fit stopped at the tolerance rather than at max_iterations or at a
  // damping that no longer finds a lower cost.
  int iterations = 0;
  bool converged = false;
};

FitResult refine_fit(const std::vector<const Sample*>& inliers, const ModelParams& init, const FitOptions& o);

// One undamped Gauss-Newton step in all of o's parameters plus the
// circumsolar h, from `at` with h = 0 (at: a fit without h, the uniform
// sky's solution): the normal equations' minimum h_step and its
// independent-sample sigma (the residual variance times (J^T W J)^-1 at h).
// At a solution of the other parameters the step's h is the score test's
// estimate, the minimum of the cost's quadratic model along h with the
// other parameters following (their gradient is zero there). ok false
// where the model is undefined at `at` or h is not identifiable.
struct CircumsolarStep {
  bool ok = false;
  double h = NAN, sigma_h = NAN;
};
CircumsolarStep circumsolar_step(const std::vector<const Sample*>& samples, const ModelParams& at,
                                 const FitOptions& o);

// Residuals of one sample's three channels (NaN where undefined).
using Residual3 = std::array<double, 3>;

// The model at fixed parameters, exp() hoisted out of the per-sample loops.
struct Predictor {
  Predictor(const ModelParams& p, LightModel model);
  // Residual of one sample and channel (NaN if undefined).
  double residual(const Sample& s, int c) const;
  // The three channels' residuals, the same values as residual(s, c).
  void residuals(const Sample& s, Residual3& out) const;
  // Largest |residual| over the channels (infinite when undefined).
  double worst(const Sample& s) const;
  LightModel model;
  std::array<double, 3> k{}, S{};
  double g = 0, h = 0;
  bool indirect = true;
};

// Residual of one sample and channel under a model (NaN if undefined).
double residual(const Sample& s, int c, const ModelParams& p, LightModel model);

// Robust BIC over a fixed set of samples: n ln(RSS_t / n) + p ln n with the
// squared residuals truncated at tol^2 (so outliers cost the same in every
// model), n = 3 * samples, p = the model's free parameters.
// effective_fraction f in (0, 1]: the samples are worth f times as many
// independent ones (cell_fraction), so the log-likelihood term is scaled by f
// and the penalty uses ln(f n): n f ln(RSS_t / n) + p ln(f n).
double robust_bic(const std::vector<const Sample*>& samples, const ModelParams& p, LightModel model,
                  int free_params, double tol, double effective_fraction = 1.0);

// The same from residuals already computed (residuals[i] of samples[i]; the
// weights are the samples'): the window's candidates are judged under one
// fit several times (inliers, tolerance, BICs at several tolerances).
double robust_bic(const std::vector<const Sample*>& samples, const std::vector<Residual3>& residuals,
                  int free_params, double tol, double effective_fraction = 1.0);

// Distinct image cells (Sample::cell) per sample: the effective fraction of
// independent samples when the samples of one cell share their errors.
double cell_fraction(const std::vector<const Sample*>& samples);

}  // namespace probeless::estimate_detail
