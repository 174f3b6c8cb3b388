// Hough voting and peak finding (see accumulator.hpp for the parameterisation).
#include "accumulator.hpp"

#include <algorithm>

namespace probeless::estimate_detail {
namespace {

// Adds w at continuous coordinate u (centre of bin i is i + 0.5), linearly split.
void splat(float* h, int n, double u, float w) {
  const double v = u - 0.5;
  if (!(v > -1.0 && v < n)) return;
  const int i = static_cast<int>(std::floor(v));
  const float f = static_cast<float>(v - i);
  if (i >= 0) h[i] += w * (1.0f - f);
  if (i + 1 < n) h[i + 1] += w * f;
}

// Offset in (-0.5, 0.5) of the vertex of the parabola through (-1, a), (0, b), (1, c).
double parabola_offset(double a, double b, double c) {
  const double d = a - 2 * b + c;
  if (!(d < 0)) return 0;
  return std::clamp(0.5 * (a - c) / d, -0.5, 0.5);
}

}  // namespace

void Histograms::add_scaled(const Histograms& other, float w) {
  if (per_channel != other.per_channel) clear(other.per_channel);
  for (std::size_t i = 0; i < bins.size(); ++i) bins[i] += w * other.bins[i];
}

void vote_ratio(const std::vector<Sample>& samples, const LogAxis& k_axis, Histograms& h) {
  for (const auto& s : samples)
    for (int c = 0; c < 3; ++c) {
      const double k = ratio_k(s, c);
      if (std::isfinite(k)) splat(h.channel(c), k_axis.bins, k_axis.coordinate(k), 1.0f);
    }
}

void vote_lines(const std::vector<Sample>& samples, const LogAxis& k_axis, const LogAxis& s_axis,
                Histograms& h) {
  const int nk = k_axis.bins, ns = s_axis.bins;
  std::vector<double> k_centres(static_cast<std::size_t>(nk));
  for (int j = 0; j < nk; ++j) k_centres[j] = k_axis.centre(j + 0.5);
  // An S this far outside [s_min, s_max] has a bin coordinate outside
  // [0, ns) whatever the log's rounding: it is dropped without taking the log.
  const double s_below = std::exp(s_axis.log_lo) * (1 - 1e-9);
  const double s_above = std::exp(s_axis.log_hi) * (1 + 1e-9);
  for (const auto& s : samples) {
    if (!s.has_indirect) continue;
    for (int c = 0; c < 3; ++c) {
      // Uniform-sky line (the vote seeds the refinement; gradients are fitted there).
      const double a = s.p_shadow[c] * s.v_lit - s.p_lit[c] * s.v_shadow;
      const double b = s.p_shadow[c] * s.cos_sun;
      const double rhs = s.p_lit[c] * s.g_shadow[c] - s.p_shadow[c] * s.g_lit[c];
      float* hc = h.channel(c);
      for (int j = 0; j < nk; ++j) {
        const double denom = a + b * k_centres[j];
        const double S = rhs / denom;
        if (!(S > 0) || !std::isfinite(S) || S < s_below || S > s_above) continue;
        const double u = s_axis.coordinate(S);
        if (u >= 0 && u < ns) hc[j * ns + static_cast<int>(u)] += 1.0f;
      }
    }
  }
}

Peak find_peak_1d(const float* h, const LogAxis& axis) {
  const int n = axis.bins;
  auto at = [&](int i) { return i >= 0 && i < n ? static_cast<double>(h[i]) : 0.0; };
  auto smooth = [&](int i) { return 0.25 * at(i - 1) + 0.5 * at(i) + 0.25 * at(i + 1); };
  int best = -1;
  double best_v = 0;
  for (int i = 0; i < n; ++i)
    if (smooth(i) > best_v) best_v = smooth(i), best = i;
  Peak p;
  if (best < 0) return p;
  p.found = true;
  const double off = parabola_offset(smooth(best - 1), smooth(best), smooth(best + 1));
  p.k = axis.centre(best + 0.5 + off);
  p.support = at(best - 1) + at(best) + at(best + 1);
  return p;
}

namespace {

// The 1-2-1 x 1-2-1 smoothing of the 2-D vote at (j, i), its terms summed in
// the stencil's order; a term outside the histogram would add 0 and is skipped
// (the sum is the same).
double smooth_2d(const float* h, int nk, int ns, int j, int i) {
  double v = 0;
  for (int dj = -1; dj <= 1; ++dj) {
    const int jj = j + dj;
    if (jj < 0 || jj >= nk) continue;
    for (int di = -1; di <= 1; ++di) {
      const int ii = i + di;
      if (ii < 0 || ii >= ns) continue;
      v += (2 - std::abs(dj)) * (2 - std::abs(di)) * static_cast<double>(h[jj * ns + ii]);
    }
  }
  return v / 16.0;
}

}  // namespace

Peak find_peak_2d(const float* h, const LogAxis& k_axis, const LogAxis& s_axis) {
  const int nk = k_axis.bins, ns = s_axis.bins;
  auto at = [&](int j, int i) {
    return j >= 0 && j < nk && i >= 0 && i < ns ? static_cast<double>(h[j * ns + i]) : 0.0;
  };
  auto smooth = [&](int j, int i) { return smooth_2d(h, nk, ns, j, i); };
  int bj = -1, bi = -1;
  double best_v = 0;
  for (int j = 0; j < nk; ++j)
    for (int i = 0; i < ns; ++i) {
      if (!(h[j * ns + i] > 0)) continue;
      const double v = smooth(j, i);  // once per bin
      if (v > best_v) best_v = v, bj = j, bi = i;
    }
  Peak p;
  if (bj < 0) return p;
  p.found = true;
  const double ok = parabola_offset(smooth(bj - 1, bi), smooth(bj, bi), smooth(bj + 1, bi));
  const double os = parabola_offset(smooth(bj, bi - 1), smooth(bj, bi), smooth(bj, bi + 1));
  p.k = k_axis.centre(bj + 0.5 + ok);
  p.s = s_axis.centre(bi + 0.5 + os);
  for (int dj = -1; dj <= 1; ++dj)
    for (int di = -1; di <= 1; ++di) p.support += at(bj + dj, bi + di);
  return p;
}

}  // namespace probeless::estimate_detail
