// Robust refinement by Levenberg-Marquardt (see refine.hpp for the residual,
// the solver and the uncertainty).
#include "refine.hpp"

#include "sample_terms.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace probeless::estimate_detail {
namespace {

constexpr double kLogKLo = -9.210340371976184;  // log(1e-4): k stays in the defined region
constexpr double kLogKHi = 9.210340371976184;
constexpr double kGLo = -3.0, kGHi = 1.5;  // sky radiance stays >= 0
constexpr double kHLo = -1.0, kHHi = 4.0;  // -1: the hidden sky would carry no light
constexpr int kMaxParams = 8;
constexpr int kMinClusters = 5;  // fewer cells cannot measure their own scatter

using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxParams, 1>;
using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxParams, kMaxParams>;

// Parameter layout: log k (3), then log S (3, with a free level), then g, then h.
struct Layout {
  bool level = false, gradient = false, halo = false;
  int size() const { return 3 + (level ? 3 : 0) + (gradient ? 1 : 0) + (halo ? 1 : 0); }
  int sigma(int c) const { return 3 + c; }
  int g() const { return level ? 6 : 3; }
  int h() const { return g() + (gradient ? 1 : 0); }
  Vec pack(const ModelParams& p) const {
    Vec v(size());
    for (int c = 0; c < 3; ++c) v[c] = p.log_k[c];
    if (level)
      for (int c = 0; c < 3; ++c) v[sigma(c)] = p.log_s[c];
    if (gradient) v[g()] = p.g;
    if (halo) v[h()] = p.h;
    return v;
  }
  ModelParams unpack(const Vec& v, ModelParams p) const {
    for (int c = 0; c < 3; ++c) p.log_k[c] = v[c];
    if (level)
      for (int c = 0; c < 3; ++c) p.log_s[c] = v[sigma(c)];
    p.g = gradient ? v[g()] : 0.0;
    p.h = halo ? v[h()] : 0.0;
    return p;
  }
  void clamp(Vec& v) const {
    for (int c = 0; c < 3; ++c) v[c] = std::clamp(v[c], kLogKLo, kLogKHi);
    if (gradient) v[g()] = std::clamp(v[g()], kGLo, kGHi);
    if (halo) v[h()] = std::clamp(v[h()], kHLo, kHHi);
  }
};

using Terms = ChannelTerms<double>;

// One point of the fit: its robust cost, every sample's residual and
// derivatives (terms[3 i + c]: they serve the normal equations and the
// uncertainty without a second pass of logs), and the re-weighted normal
// equations once the point is accepted.
struct Normal {
  bool ok = false;
  double cost = 0;  // robust cost: sum w b^2 log(1 + e^2 / b^2) / 2 + prior
  Mat H;            // re-weighted J^T J
  Vec grad;         // re-weighted J^T e
  std::vector<Terms> terms;
};

// The robust cost and the terms at p (n.ok false, the rest unset, where a
// trial step left the model's defined region). Every term of the cost is
// >= 0, so its running sum never falls: once it exceeds `reject_above` the
// point cannot be accepted, and it is given up as not ok there.
void evaluate_cost(const std::vector<const Sample*>& samples, const ModelParams& p, const Layout& L,
                   const FitOptions& o, Normal& n, double reject_above = INFINITY) {
  n.ok = false;
  n.cost = 0;
  n.terms.resize(3 * samples.size());
  const double b2 = o.loss_scale * o.loss_scale;
  const double g = L.gradient ? p.g : 0.0, h = L.halo ? p.h : 0.0;
  double k[3], S[3];
  for (int c = 0; c < 3; ++c) k[c] = std::exp(p.log_k[c]), S[c] = std::exp(p.log_s[c]);
  const WantedTerms wanted{L.level, L.gradient, L.halo};  // what the normal equations read
  Terms* out = n.terms.data();
  for (const Sample* s : samples) {
    const SampleSky<double> sky = sample_sky<double>(*s, p.indirect);  // shared by the channels
    for (int c = 0; c < 3; ++c) {
      const Terms t = channel_terms_at<double>(*s, sky, c, k[c], S[c], g, h, wanted);
      if (!t.ok) return;
      *out++ = t;
      const double e2 = t.e * t.e;
      n.cost += 0.5 * s->weight * (o.robust ? b2 * std::log1p(e2 / b2) : e2);
      if (n.cost > reject_above) return;
    }
  }
  if (L.level)
    for (int c = 0; c < 3; ++c) {
      const double r = (p.log_s[c] - o.log_s_prior[c]) / o.level_prior_sigma;
      n.cost += 0.5 * r * r;
    }
  n.ok = std::isfinite(n.cost);
}

// One term's share of the normal equations: M derivatives j at parameters
// idx, robust weight w and residual e (each element adds w j_a j_b, as before).
template <int M>
[[gnu::always_inline]] inline void add_term(const int (&idx)[M], const double (&j)[M], double w, double e,
                                            double (&H)[kMaxParams][kMaxParams], double (&grad)[kMaxParams]) {
  for (int a = 0; a < M; ++a) {
    grad[idx[a]] += w * j[a] * e;
    for (int b = 0; b < M; ++b) H[idx[a]][idx[b]] += w * j[a] * j[b];
  }
}

// The terms' sums for one layout, its sizes known at compile time: log k,
// then log S (Level; only for a sample carrying G), g (Gradient), h (Halo).
// Every element sums over the terms in sample order.
template <bool Level, bool Gradient, bool Halo>
void accumulate_terms(const std::vector<const Sample*>& samples, bool indirect, const Layout& L,
                      const FitOptions& o, const Terms* t, double (&H)[kMaxParams][kMaxParams],
                      double (&grad)[kMaxParams]) {
  constexpr int kSky = (Gradient ? 1 : 0) + (Halo ? 1 : 0);
  const double b2 = o.loss_scale * o.loss_scale;
  for (const Sample* s : samples) {
    const bool level = Level && s->has_indirect && indirect;
    for (int c = 0; c < 3; ++c, ++t) {
      const double e2 = t->e * t->e;
      const double w_loss = o.robust ? 1.0 / (1.0 + e2 / b2) : 1.0;
      const double w = s->weight * w_loss;
      if (level) {
        int idx[2 + kSky] = {c, L.sigma(c)};
        double j[2 + kSky] = {t->d_kappa, t->d_sigma};
        if constexpr (Gradient) idx[2] = L.g(), j[2] = t->d_g;
        if constexpr (Halo) idx[2 + kSky - 1] = L.h(), j[2 + kSky - 1] = t->d_h;
        add_term(idx, j, w, t->e, H, grad);
      } else {
        int idx[1 + kSky] = {c};
        double j[1 + kSky] = {t->d_kappa};
        if constexpr (Gradient) idx[1] = L.g(), j[1] = t->d_g;
        if constexpr (Halo) idx[kSky] = L.h(), j[kSky] = t->d_h;
        add_term(idx, j, w, t->e, H, grad);
      }
    }
  }
}

// The re-weighted normal equations from the terms evaluate_cost left in n.
void accumulate_normal(const std::vector<const Sample*>& samples, const ModelParams& p, const Layout& L,
                       const FitOptions& o, Normal& n) {
  const int np = L.size();
  // Plain arrays in the loop (each element sums in sample order, as Eigen's would).
  double H[kMaxParams][kMaxParams] = {}, grad[kMaxParams] = {};
  const Terms* t = n.terms.data();
  const auto run = [&]<bool Level, bool Gradient, bool Halo>() {
    accumulate_terms<Level, Gradient, Halo>(samples, p.indirect, L, o, t, H, grad);
  };
  const int kind = (L.level ? 4 : 0) + (L.gradient ? 2 : 0) + (L.halo ? 1 : 0);
  switch (kind) {
    case 0:
      run.template operator()<false, false, false>();
      break;
    case 1:
      run.template operator()<false, false, true>();
      break;
    case 2:
      run.template operator()<false, true, false>();
      break;
    case 3:
      run.template operator()<false, true, true>();
      break;
    case 4:
      run.template operator()<true, false, false>();
      break;
    case 5:
      run.template operator()<true, false, true>();
      break;
    case 6:
      run.template operator()<true, true, false>();
      break;
    default:
      run.template operator()<true, true, true>();
      break;
  }
  if (L.level)
    for (int c = 0; c < 3; ++c) {
      // The prior's residual r has the derivative 1 / sigma.
      const double r = (p.log_s[c] - o.log_s_prior[c]) / o.level_prior_sigma;
      grad[L.sigma(c)] += r / o.level_prior_sigma;
      H[L.sigma(c)][L.sigma(c)] += 1.0 / (o.level_prior_sigma * o.level_prior_sigma);
    }
  n.H.resize(np, np);
  n.grad.resize(np);
  for (int a = 0; a < np; ++a) {
    n.grad[a] = grad[a];
    for (int b = 0; b < np; ++b) n.H(a, b) = H[a][b];
  }
}

// Pseudo-inverse of a symmetric positive semi-definite matrix.
Mat pseudo_inverse(const Mat& H) {
  Eigen::SelfAdjointEigenSolver<Mat> es(H);
  const auto& ev = es.eigenvalues();
  const double tol = 1e-10 * std::max(1e-300, ev.cwiseAbs().maxCoeff());
  Vec inv(ev.size());
  for (int i = 0; i < ev.size(); ++i) inv[i] = ev[i] > tol ? 1.0 / ev[i] : 0.0;
  return es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
}

// Cluster-robust ("sandwich") pieces: the robustly weighted score J^T W e
// summed per image cell, and the sum over cells of its outer product. Samples
// of one cell share their errors, so their scores add before squaring.
struct ClusterScores {
  int clusters = 0;
  Mat meat;
};

// The terms are those of the solution (Normal::terms, every one defined). The
// samples are visited in cell order (a sort of their indices by cell).
ClusterScores cluster_scores(const std::vector<const Sample*>& samples, const std::vector<Terms>& terms,
                             const ModelParams& p, const Layout& L, const FitOptions& o) {
  ClusterScores out;
  const int np = L.size();
  out.meat = Mat::Zero(np, np);
  std::vector<std::size_t> order(samples.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return samples[a]->cell < samples[b]->cell; });
  const double b2 = o.loss_scale * o.loss_scale;
  Vec score = Vec::Zero(np);
  const auto close_cell = [&] {
    out.meat += score * score.transpose();
    score.setZero();
    ++out.clusters;
  };
  for (std::size_t i = 0; i < order.size(); ++i) {
    const Sample& s = *samples[order[i]];
    if (i > 0 && s.cell != samples[order[i - 1]]->cell) close_cell();
    for (int c = 0; c < 3; ++c) {
      const Terms& t = terms[3 * order[i] + static_cast<std::size_t>(c)];
      const double w = s.weight * (o.robust ? 1.0 / (1.0 + t.e * t.e / b2) : 1.0);
      score[c] += w * t.d_kappa * t.e;
      if (L.level && s.has_indirect && p.indirect) score[L.sigma(c)] += w * t.d_sigma * t.e;
      if (L.gradient) score[L.g()] += w * t.d_g * t.e;
      if (L.halo) score[L.h()] += w * t.d_h * t.e;
    }
  }
  if (!order.empty()) close_cell();
  return out;
}

}  // namespace

Predictor::Predictor(const ModelParams& p, LightModel m) : model(m), indirect(p.indirect) {
  g = m == LightModel::SunGradientSky ? p.g : 0.0;
  h = m == LightModel::SunGradientSky ? p.h : 0.0;
  for (int c = 0; c < 3; ++c) k[c] = std::exp(p.log_k[c]), S[c] = std::exp(p.log_s[c]);
}

double Predictor::residual(const Sample& s, int c) const {
  if (model == LightModel::SkyOnly) {
    // No sun: the shadow/lit ratio is the ratio of the sky (and indirect) terms.
    const bool with_g = indirect && s.has_indirect;
    const double es = s.v_shadow + (with_g ? s.g_shadow[c] : 0.0);
    const double el = s.v_lit + (with_g ? s.g_lit[c] : 0.0);
    return s.log_ratio[c] - std::log(es / el);
  }
  double e = NAN;
  return channel_residual_at<double>(s, c, k[c], S[c], g, indirect, h, e) ? e : NAN;
}

void Predictor::residuals(const Sample& s, Residual3& out) const {
  if (model == LightModel::SkyOnly) {
    for (int c = 0; c < 3; ++c) out[static_cast<std::size_t>(c)] = residual(s, c);
    return;
  }
  const SampleSky<double> sky = sample_sky<double>(s, indirect);  // shared by the channels
  for (int c = 0; c < 3; ++c) {
    double e = NAN;
    out[static_cast<std::size_t>(c)] = channel_residual_at<double>(s, sky, c, k[c], S[c], g, h, e) ? e : NAN;
  }
}

double Predictor::worst(const Sample& s) const {
  double w = 0;
  for (int c = 0; c < 3; ++c) {
    const double e = residual(s, c);
    if (!std::isfinite(e)) return INFINITY;
    w = std::max(w, std::abs(e));
  }
  return w;
}

double residual(const Sample& s, int c, const ModelParams& p, LightModel model) {
  return Predictor(p, model).residual(s, c);
}

double cell_fraction(const std::vector<const Sample*>& samples) {
  if (samples.empty()) return 1.0;
  std::vector<std::int32_t> cells;
  cells.reserve(samples.size());
  for (const Sample* s : samples) cells.push_back(s->cell);
  std::sort(cells.begin(), cells.end());
  const auto distinct = std::unique(cells.begin(), cells.end()) - cells.begin();
  return static_cast<double>(distinct) / static_cast<double>(samples.size());
}

namespace {

// The BIC from the truncated weighted RSS and the weighted count.
double bic_of(double rss, double wsum, int free_params, double effective_fraction) {
  const double n = std::max(1.0, wsum);
  // Correlated samples: the log-likelihood of n samples is worth that of
  // f n independent ones (f = effective_fraction), and so is the penalty's n.
  const double f = std::clamp(effective_fraction, 1e-6, 1.0);
  return f * n * std::log(std::max(rss / n, 1e-300)) + free_params * std::log(std::max(1.0, f * n));
}

// The truncated squared residual (undefined residuals cost the cap).
double capped_square(double e, double cap) { return std::isfinite(e) ? std::min(e * e, cap) : cap; }

}  // namespace

double robust_bic(const std::vector<const Sample*>& samples, const ModelParams& p, LightModel model,
                  int free_params, double tol, double effective_fraction) {
  double rss = 0, wsum = 0;
  const double cap = tol * tol;
  const Predictor pred(p, model);
  for (const Sample* s : samples) {
    for (int c = 0; c < 3; ++c) rss += s->weight * capped_square(pred.residual(*s, c), cap);
    wsum += 3 * s->weight;
  }
  return bic_of(rss, wsum, free_params, effective_fraction);
}

double robust_bic(const std::vector<const Sample*>& samples, const std::vector<Residual3>& residuals,
                  int free_params, double tol, double effective_fraction) {
  if (residuals.size() != samples.size())
    throw std::invalid_argument("robust_bic: " + std::to_string(residuals.size()) + " residuals for " +
                                std::to_string(samples.size()) + " samples");
  double rss = 0, wsum = 0;
  const double cap = tol * tol;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const double w = samples[i]->weight;
    for (int c = 0; c < 3; ++c) rss += w * capped_square(residuals[i][static_cast<std::size_t>(c)], cap);
    wsum += 3 * w;
  }
  return bic_of(rss, wsum, free_params, effective_fraction);
}

namespace {

// How the iteration ended (FitResult::iterations, converged).
struct Stop {
  int iterations = 0;
  bool converged = false;
};

// Damped Gauss-Newton (Levenberg-Marquardt) from p, at most max_iterations
// steps; p and cur hold the last accepted point and its normal equations.
// The re-weighted step's fixed point is a stationary point of the Cauchy
// cost (its gradient is J^T W e), so the iteration heads to the cost's
// minimum, linearly: a stop at the cap leaves the remainder of that path.
Stop levenberg_marquardt(const std::vector<const Sample*>& inliers, const Layout& L, const FitOptions& o,
                         ModelParams& p, Normal& cur) {
  double lambda = 1e-3;
  Normal next;
  Stop stop;
  while (stop.iterations < o.max_iterations) {
    ++stop.iterations;
    Mat A = cur.H;
    for (int i = 0; i < A.rows(); ++i) A(i, i) += lambda * std::max(A(i, i), 1e-9);
    // cost ~ |e + J dp|^2 / 2 with J = de/dp: the damped Gauss-Newton step is -(J^T J + D)^-1 J^T e.
    const Vec step = -A.ldlt().solve(cur.grad);
    if (!step.allFinite()) break;
    Vec v = L.pack(p) + step;
    L.clamp(v);
    const ModelParams trial = L.unpack(v, p);
    evaluate_cost(inliers, trial, L, o, next, cur.cost);
    if (next.ok && next.cost <= cur.cost) {
      // Converged far below the statistical precision (1e-5 in log k is 0.001 %).
      const bool converged = (L.pack(trial) - L.pack(p)).cwiseAbs().maxCoeff() < 1e-5 ||
                             cur.cost - next.cost <= 1e-9 * std::max(1e-12, cur.cost);
      p = trial;
      accumulate_normal(inliers, p, L, o, next);
      std::swap(cur, next);
      lambda = std::max(1e-9, lambda / 3);
      if (converged) {
        stop.converged = true;
        break;
      }
    } else {
      lambda *= 8;
      if (lambda > 1e8) break;
    }
  }
  return stop;
}

// The parameters' covariance at the solution: the independent-sample one
// scaled by the residual variance, widened to the cells' sandwich estimate.
void put_uncertainty(const std::vector<const Sample*>& inliers, const ModelParams& p, const Layout& L,
                     const FitOptions& o, const Normal& cur, FitResult& out) {
  // Residual variance of the inliers (plain, weighted), for scaling the covariance.
  double rss = 0, wsum = 0;
  const Terms* t = cur.terms.data();
  for (const Sample* s : inliers)
    for (int c = 0; c < 3; ++c, ++t) rss += s->weight * t->e * t->e, wsum += s->weight;
  const double dof = std::max(1.0, wsum - L.size());
  const double var = std::max(rss / dof, 1e-12);
  const Mat h_inv = pseudo_inverse(cur.H);
  const Mat cov_iid = h_inv * var;
  const ClusterScores scores = cluster_scores(inliers, cur.terms, p, L, o);
  out.clusters = scores.clusters;
  Mat cov = cov_iid;
  if (scores.clusters >= kMinClusters) {
    // Sandwich H^-1 (sum over cells of g g^T) H^-1 with the small-sample
    // factor G / (G - 1); never below the independent-sample covariance.
    const double gc = scores.clusters;
    const Mat sandwich = h_inv * scores.meat * h_inv * (gc / (gc - 1));
    for (int i = 0; i < cov.rows(); ++i) cov(i, i) = std::max(cov_iid(i, i), sandwich(i, i));
  } else {
    // Too few cells to measure their scatter: each cell counts as one sample.
    const double n = static_cast<double>(inliers.size());
    cov *= n / std::max(1, scores.clusters);
  }
  for (int c = 0; c < 3; ++c) {
    out.sigma_log_k_iid[c] = std::sqrt(std::max(0.0, cov_iid(c, c)));
    out.sigma_log_k[c] = std::sqrt(std::max(0.0, cov(c, c)));
    if (L.level) out.sigma_log_s[c] = std::sqrt(std::max(0.0, cov(L.sigma(c), L.sigma(c))));
  }
  if (L.gradient) out.sigma_g = std::sqrt(std::max(0.0, cov(L.g(), L.g())));
  if (L.halo) out.sigma_h = std::sqrt(std::max(0.0, cov(L.h(), L.h())));
}

}  // namespace

FitResult refine_fit(const std::vector<const Sample*>& inliers, const ModelParams& init,
                     const FitOptions& o) {
  FitResult out;
  out.params = init;
  if (inliers.empty()) return out;
  Layout L;
  L.level = o.fit_level;
  L.gradient = o.model == LightModel::SunGradientSky && o.fit_gradient;
  L.halo = o.model == LightModel::SunGradientSky && o.fit_circumsolar;
  ModelParams p = init;
  if (!L.gradient) p.g = 0;
  if (!L.halo) p.h = 0;
  {
    Vec v = L.pack(p);
    L.clamp(v);
    p = L.unpack(v, p);
  }
  Normal cur;
  evaluate_cost(inliers, p, L, o, cur);
  if (!cur.ok) return out;
  accumulate_normal(inliers, p, L, o, cur);
  const Stop stop = levenberg_marquardt(inliers, L, o, p, cur);
  out.iterations = stop.iterations;
  out.converged = stop.converged;
  out.ok = true;
  out.params = p;
  if (!o.uncertainty) return out;

  put_uncertainty(inliers, p, L, o, cur, out);
  return out;
}

CircumsolarStep circumsolar_step(const std::vector<const Sample*>& samples, const ModelParams& at,
                                 const FitOptions& o) {
  CircumsolarStep out;
  if (samples.empty()) return out;
  Layout L;
  L.level = o.fit_level;
  L.gradient = false;
  L.halo = true;
  ModelParams p = at;
  p.g = 0;
  p.h = 0;
  Normal n;
  evaluate_cost(samples, p, L, o, n);
  if (!n.ok) return out;
  accumulate_normal(samples, p, L, o, n);
  const Mat h_inv = pseudo_inverse(n.H);
  const int ih = L.h();
  if (!(h_inv(ih, ih) > 0)) return out;
  const Vec step = -h_inv * n.grad;
  double rss = 0, wsum = 0;
  const Terms* t = n.terms.data();
  for (const Sample* s : samples)
    for (int c = 0; c < 3; ++c, ++t) rss += s->weight * t->e * t->e, wsum += s->weight;
  const double var = std::max(rss / std::max(1.0, wsum - L.size()), 1e-12);
  out.h = step[ih];
  out.sigma_h = std::sqrt(h_inv(ih, ih) * var);
  out.ok = std::isfinite(out.h) && std::isfinite(out.sigma_h);
  return out;
}

}  // namespace probeless::estimate_detail
