// G's level bracket (see level_bracket.hpp).
#include "level_bracket.hpp"

#include <algorithm>
#include <cmath>

namespace probeless::estimate_detail {

namespace {

// Per channel, the median over the samples of k_of(sample, channel), the
// samples it gives no finite k for left out (NaN when none is left).
template <typename KOf>
std::array<double, 3> median_k_per_channel(const std::vector<const Sample*>& samples, KOf&& k_of) {
  std::array<double, 3> out{NAN, NAN, NAN};
  std::vector<double> v;
  v.reserve(samples.size());
  for (int c = 0; c < 3; ++c) {
    v.clear();
    for (const Sample* x : samples) {
      const double k = k_of(*x, c);
      if (std::isfinite(k)) v.push_back(k);
    }
    if (v.empty()) continue;
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    out[static_cast<std::size_t>(c)] = *mid;
  }
  return out;
}

}  // namespace

std::array<double, 3> k_at_indirect_share(const std::vector<const Sample*>& samples, double h) {
  if (!(h > 0 && h < 1)) return {NAN, NAN, NAN};
  return median_k_per_channel(samples, [h](const Sample& x, int c) {
    if (!x.has_indirect || !(x.g_shadow[c] > 0)) return double(NAN);
    const double gs = x.v_shadow * h / (1 - h), gl = gs * x.g_lit[c] / x.g_shadow[c];
    const double r = std::exp(x.log_ratio[c]);
    return ((x.v_shadow + gs) / r - x.v_lit - gl) / x.cos_sun;
  });
}

std::array<double, 3> plausible_line_log_k(const std::array<double, 3>& lines_log_k,
                                           const std::array<double, 3>& cap_k) {
  std::array<double, 3> out = lines_log_k;
  for (std::size_t c = 0; c < 3; ++c)
    if (cap_k[c] > 0) out[c] = std::min(out[c], std::log(cap_k[c]));
  return out;
}

std::array<double, 3> k_without_indirect(const std::vector<const Sample*>& samples) {
  return median_k_per_channel(samples, [](const Sample& x, int c) {
    return (x.v_shadow / std::exp(x.log_ratio[c]) - x.v_lit) / x.cos_sun;
  });
}

std::array<double, 3> albedo_level_var(const std::array<double, 3>& g_shift_log_k, double albedo_log_sigma) {
  std::array<double, 3> out{};
  for (std::size_t c = 0; c < 3; ++c) {
    const double d = -std::expm1(-g_shift_log_k[c]);  // 1 - k_without_G / k
    out[c] = std::isfinite(d) ? std::pow(albedo_log_sigma * d, 2) : 0.0;
  }
  return out;
}

}  // namespace probeless::estimate_detail
