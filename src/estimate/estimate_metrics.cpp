// Accuracy metrics of `probeless eval` (definitions in estimate.hpp).
#include "probeless/estimate.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace probeless {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

double angle_deg(const cv::Vec3d& a, const cv::Vec3d& b) {
  const double na = cv::norm(a), nb = cv::norm(b);
  if (!(na > 0) || !(nb > 0)) return NAN;
  return std::acos(std::clamp(a.dot(b) / (na * nb), -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

// Each channel divided by E_sky_up + max(0, s_z) E_sun_perp of the same light.
cv::Vec3d balanced(const Rgb& v, const Rgb& sky, const Rgb& sun, const cv::Vec3d& s) {
  cv::Vec3d out;
  for (int c = 0; c < 3; ++c) out[c] = v[c] / (sky[c] + std::max(0.0, s[2]) * sun[c]);
  return out;
}

double up_level(const Rgb& sky, const Rgb& sun, const cv::Vec3d& s) {
  const double z = std::max(0.0, s[2]);
  return 0.2126 * (sky[0] + z * sun[0]) + 0.7152 * (sky[1] + z * sun[1]) + 0.0722 * (sky[2] + z * sun[2]);
}

std::size_t frames(const std::vector<Illumination>& e, const std::vector<TruthLight>& t) {
  return std::min(e.size(), t.size());
}

template <typename F>
double median_color(const std::vector<Illumination>& est, const std::vector<TruthLight>& truth, F pick) {
  std::vector<double> v;
  for (std::size_t i = 0; i < frames(est, truth); ++i) {
    const auto& e = est[i];
    const auto& t = truth[i];
    if (!e.valid) continue;
    const double a = angle_deg(balanced(pick(e.sky_irradiance, e.sun_irradiance), e.sky_irradiance,
                                        e.sun_irradiance, e.sun_direction_enu),
                               balanced(pick(t.sky_irradiance, t.sun_irradiance), t.sky_irradiance,
                                        t.sun_irradiance, t.sun_direction_enu));
    if (std::isfinite(a)) v.push_back(a);
  }
  return median(v);
}

}  // namespace

double sun_present_accuracy(const std::vector<Illumination>& est, const std::vector<TruthLight>& truth) {
  const std::size_t n = frames(est, truth);
  if (n == 0) return NAN;
  std::size_t right = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const SunPresence want = truth[i].sun_present ? SunPresence::Present : SunPresence::Absent;
    right += est[i].valid && est[i].sun_presence == want ? 1 : 0;
  }
  return static_cast<double>(right) / n;
}

Rgb ratio_rel_err_rgb(const std::vector<Illumination>& est, const std::vector<TruthLight>& truth) {
  Rgb out{NAN, NAN, NAN};
  for (int c = 0; c < 3; ++c) {
    std::vector<double> v;
    for (std::size_t i = 0; i < frames(est, truth); ++i) {
      const auto& e = est[i];
      const auto& t = truth[i];
      if (!e.valid || !e.sun_present || !t.sun_present || !(t.sky_irradiance[c] > 0)) continue;
      const double k_true = t.sun_irradiance[c] / t.sky_irradiance[c];
      v.push_back(std::abs(e.ratio_sun_over_sky[c] - k_true) / k_true);
    }
    out[c] = median(v);
  }
  return out;
}

namespace {

// Frames where both the estimate and the truth have a sun: f(e, t, k_true).
template <typename F>
void for_sun_frames(const std::vector<Illumination>& est, const std::vector<TruthLight>& truth, F f) {
  for (std::size_t i = 0; i < frames(est, truth); ++i) {
    const auto& e = est[i];
    const auto& t = truth[i];
    if (!e.valid || !e.sun_present || !t.sun_present) continue;
    Rgb k_true{};
    bool ok = true;
    for (int c = 0; c < 3; ++c) {
      ok = ok && t.sky_irradiance[c] > 0;
      k_true[c] = ok ? t.sun_irradiance[c] / t.sky_irradiance[c] : NAN;
    }
    if (ok) f(e, k_true);
  }
}

}  // namespace

double ratio_p90_rel_err(const std::vector<Illumination>& est, const std::vector<TruthLight>& truth) {
  std::vector<double> worst;
  for_sun_frames(est, truth, [&](const Illumination& e, const Rgb& k) {
    double w = 0;
    for (int c = 0; c < 3; ++c) w = std::max(w, std::abs(e.ratio_sun_over_sky[c] - k[c]) / k[c]);
    worst.push_back(std::isfinite(e.ratio_sun_over_sky[0] + e.ratio_sun_over_sky[1] + e.ratio_sun_over_sky[2])
                        ? w
                        : INFINITY);
  });
  if (worst.empty()) return NAN;
  std::sort(worst.begin(), worst.end());
  // Nearest rank: the smallest value with at least 90 % of the frames at or below it.
  const auto rank = static_cast<std::size_t>(std::ceil(0.9 * static_cast<double>(worst.size()) - 1e-9));
  return worst[std::max<std::size_t>(rank, 1) - 1];
}

double ratio_uncertainty_coverage(const std::vector<Illumination>& est, const std::vector<TruthLight>& truth,
                                  double n_sigma) {
  std::size_t n = 0, inside = 0;
  for_sun_frames(est, truth, [&](const Illumination& e, const Rgb& k) {
    bool in = true;
    for (int c = 0; c < 3; ++c)
      in = in && std::abs(e.ratio_sun_over_sky[c] - k[c]) <= n_sigma * e.ratio_uncertainty[c];
    ++n;
    inside += in ? 1 : 0;
  });
  return n == 0 ? NAN : static_cast<double>(inside) / static_cast<double>(n);
}

double ratio_error_over_sigma_median(const std::vector<Illumination>& est,
                                     const std::vector<TruthLight>& truth) {
  std::vector<double> z;
  for_sun_frames(est, truth, [&](const Illumination& e, const Rgb& k) {
    for (int c = 0; c < 3; ++c) {
      const double sigma = e.ratio_uncertainty[c];
      const double err = std::abs(e.ratio_sun_over_sky[c] - k[c]);
      z.push_back(sigma > 0 && std::isfinite(err) ? err / sigma : INFINITY);
    }
  });
  return median(z);
}

namespace {

// Ranks 1..n, ties sharing their mean rank.
std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double mean_rank = 0.5 * static_cast<double>(i + j) + 1;
    for (std::size_t m = i; m <= j; ++m) r[order[m]] = mean_rank;
    i = j + 1;
  }
  return r;
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const auto n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ma += a[i] / n, mb += b[i] / n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  // Ranks are multiples of 0.5: a constant series has (rounding aside) none.
  const double tiny = 1e-9 * n;
  return saa > tiny && sbb > tiny ? sab / std::sqrt(saa * sbb) : NAN;
}

}  // namespace

double confidence_error_correlation(const std::vector<Illumination>& est,
                                    const std::vector<TruthLight>& truth) {
  std::vector<double> confidence, error;
  for_sun_frames(est, truth, [&](const Illumination& e, const Rgb& k) {
    double worst = 0;
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(e.ratio_sun_over_sky[c] - k[c]) / k[c]);
    if (!std::isfinite(worst) || !std::isfinite(e.confidence)) return;
    confidence.push_back(e.confidence);
    error.push_back(worst);
  });
  if (confidence.size() < 3) return NAN;
  return pearson(ranks(confidence), ranks(error));
}

double sun_confidence_min(const std::vector<Illumination>& est, const std::vector<TruthLight>& truth) {
  double lowest = INFINITY;
  for_sun_frames(est, truth,
                 [&](const Illumination& e, const Rgb&) { lowest = std::min(lowest, e.confidence); });
  return std::isfinite(lowest) ? lowest : NAN;
}

double sky_color_err_deg(const std::vector<Illumination>& est, const std::vector<TruthLight>& truth) {
  return median_color(est, truth, [](const Rgb& sky, const Rgb&) { return sky; });
}

double sun_color_err_deg(const std::vector<Illumination>& est, const std::vector<TruthLight>& truth) {
  std::vector<Illumination> e;
  std::vector<TruthLight> t;
  for (std::size_t i = 0; i < frames(est, truth); ++i)
    if (est[i].sun_present && truth[i].sun_present) e.push_back(est[i]), t.push_back(truth[i]);
  return median_color(e, t, [](const Rgb&, const Rgb& sun) { return sun; });
}

double level_tracking_rel_err(const std::vector<Illumination>& est, const std::vector<TruthLight>& truth) {
  // Each frame against the first frame of the same light model: the metric is
  // about following the camera's gain, and a model switch (SkyOnly before the
  // first shadow evidence -> a sun model) sets the level from other evidence.
  std::vector<double> v;
  // The expected level follows the gain times the true light (a cloud lowers
  // the true level as much as a gain step does); with constant light it is
  // the gain alone.
  std::array<double, 4> l0{NAN, NAN, NAN, NAN}, g0{NAN, NAN, NAN, NAN};
  for (std::size_t i = 0; i < frames(est, truth); ++i) {
    const auto& e = est[i];
    const auto& t = truth[i];
    if (!e.valid || !(t.exposure_factor > 0)) continue;
    const double l = up_level(e.sky_irradiance, e.sun_irradiance, e.sun_direction_enu);
    double light = up_level(t.sky_irradiance, t.sun_present ? t.sun_irradiance : Rgb{}, t.sun_direction_enu);
    if (!(light > 0) || !std::isfinite(light)) light = 1;  // no true light given: the gain alone
    if (!(l > 0) || !std::isfinite(l)) continue;
    const auto m = std::min<std::size_t>(static_cast<std::size_t>(e.model), l0.size() - 1);
    const double g = t.exposure_factor * light;
    if (!std::isfinite(l0[m])) {
      l0[m] = l;
      g0[m] = g;
      continue;
    }
    v.push_back(std::abs((l / l0[m]) / (g / g0[m]) - 1.0));
  }
  return median(v);
}

double sun_direction_err_deg(const std::vector<Illumination>& est, const std::vector<TruthLight>& truth) {
  std::vector<double> v;
  for (std::size_t i = 0; i < frames(est, truth); ++i) {
    if (!truth[i].sun_present) continue;
    const double a = angle_deg(est[i].sun_direction_enu, truth[i].sun_direction_enu);
    if (std::isfinite(a)) v.push_back(a);
  }
  return median(v);
}

}  // namespace probeless
