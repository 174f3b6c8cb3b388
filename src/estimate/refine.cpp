// Ceres refinement (see refine.hpp for the residual and the uncertainty).
#include "refine.hpp"

#include <ceres/ceres.h>

#include <algorithm>

namespace probeless::estimate_detail {
namespace {

struct RatioResidual {
  const Sample* s;
  bool gradient;
  template <typename T>
  bool operator()(const T* log_k, const T* log_s, const T* g, T* r) const {
    using std::exp;
    const T gg = gradient ? g[0] : T(0);
    for (int c = 0; c < 3; ++c) {
      T pred;
      const T S = s->has_indirect ? exp(log_s[c]) : T(1);
      if (!predict_log_ratio(*s, c, S, exp(log_k[c]), gg, pred)) return false;
      r[c] = T(s->log_ratio[c]) - pred;
    }
    return true;
  }
};

struct LevelPrior {
  std::array<double, 3> mean;
  double sigma;
  template <typename T>
  bool operator()(const T* log_s, T* r) const {
    for (int c = 0; c < 3; ++c) r[c] = (log_s[c] - T(mean[c])) / T(sigma);
    return true;
  }
};

}  // namespace

double residual(const Sample& s, int c, const ModelParams& p, LightModel model) {
  if (model == LightModel::SkyOnly) {
    // No sun: the shadow/lit ratio is the ratio of sky (and indirect) terms.
    const double S = 1.0;
    const double es = S * s.v_shadow + s.g_shadow[c], el = S * s.v_lit + s.g_lit[c];
    return s.log_ratio[c] - std::log(es / el);
  }
  const double g = model == LightModel::SunGradientSky ? p.g : 0.0;
  const double S = s.has_indirect ? std::exp(p.log_s[c]) : 1.0;
  double pred;
  if (!predict_log_ratio(s, c, S, std::exp(p.log_k[c]), g, pred)) return NAN;
  return s.log_ratio[c] - pred;
}

double robust_bic(const std::vector<const Sample*>& samples, const ModelParams& p, LightModel model,
                  int free_params, double tol) {
  double rss = 0;
  const double cap = tol * tol;
  for (const Sample* s : samples)
    for (int c = 0; c < 3; ++c) {
      const double e = residual(*s, c, p, model);
      rss += s->weight * (std::isfinite(e) ? std::min(e * e, cap) : cap);
    }
  double wsum = 0;
  for (const Sample* s : samples) wsum += 3 * s->weight;
  const double n = std::max(1.0, wsum);
  return n * std::log(std::max(rss / n, 1e-300)) + free_params * std::log(n);
}

FitResult refine_fit(const std::vector<const Sample*>& inliers, const ModelParams& init,
                     const FitOptions& o) {
  FitResult out;
  out.params = init;
  if (inliers.empty()) return out;
  const bool gradient = o.model == LightModel::SunGradientSky;
  ModelParams p = init;
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  double* k = p.log_k.data();
  double* s = p.log_s.data();
  double* g = &p.g;
  for (const Sample* smp : inliers) {
    auto* cost = new ceres::AutoDiffCostFunction<RatioResidual, 3, 3, 3, 1>(new RatioResidual{smp, gradient});
    ceres::LossFunction* loss =
        o.robust ? static_cast<ceres::LossFunction*>(new ceres::CauchyLoss(o.loss_scale)) : nullptr;
    if (smp->weight != 1.0) loss = new ceres::ScaledLoss(loss, smp->weight, ceres::TAKE_OWNERSHIP);
    problem.AddResidualBlock(cost, loss, k, s, g);
  }
  if (o.fit_level) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<LevelPrior, 3, 3>(new LevelPrior{o.log_s_prior, o.level_prior_sigma}),
        nullptr, s);
  } else {
    problem.SetParameterBlockConstant(s);
  }
  if (gradient) {
    problem.SetParameterLowerBound(g, 0, -3.0);
    problem.SetParameterUpperBound(g, 0, 1.5);
  } else {
    problem.SetParameterBlockConstant(g);
  }
  for (int c = 0; c < 3; ++c) {  // k within the voted range keeps the solver in the defined region
    problem.SetParameterLowerBound(k, c, std::log(1e-4));
    problem.SetParameterUpperBound(k, c, std::log(1e4));
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = o.max_iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) return out;
  for (double v : p.log_k)
    if (!std::isfinite(v)) return out;
  out.ok = true;
  out.params = p;

  // Residual variance of the inliers (plain, weighted), for scaling the covariance.
  double rss = 0, wsum = 0;
  for (const Sample* smp : inliers)
    for (int c = 0; c < 3; ++c) {
      const double e = residual(*smp, c, p, o.model);
      if (std::isfinite(e)) rss += smp->weight * e * e, wsum += smp->weight;
    }
  const int n_params = 3 + (o.fit_level ? 3 : 0) + (gradient ? 1 : 0);
  const double dof = std::max(1.0, wsum - n_params);
  const double var = std::max(rss / dof, 1e-12);

  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.null_space_rank = -1;  // tolerate rank deficiency (e.g. a single normal direction)
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> blocks{{k, k}};
  if (o.fit_level) blocks.emplace_back(s, s);
  if (gradient) blocks.emplace_back(g, g);
  if (cov.Compute(blocks, &problem)) {
    double ck[9];
    if (cov.GetCovarianceBlock(k, k, ck))
      for (int c = 0; c < 3; ++c) out.sigma_log_k[c] = std::sqrt(std::max(0.0, ck[4 * c] * var));
    if (o.fit_level && cov.GetCovarianceBlock(s, s, ck))
      for (int c = 0; c < 3; ++c) out.sigma_log_s[c] = std::sqrt(std::max(0.0, ck[4 * c] * var));
    double cg;
    if (gradient && cov.GetCovarianceBlock(g, g, &cg)) out.sigma_g = std::sqrt(std::max(0.0, cg * var));
  }
  return out;
}

}  // namespace probeless::estimate_detail
