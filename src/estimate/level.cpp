// Absolute level: albedo prior and white balance (see level.hpp).
#include "level.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace probeless::estimate_detail {

double exposure_level(const ExposureInput& exposure) {
  const auto usable = [](double v) { return std::isfinite(v) && v > 0; };
  if (exposure.camera_exposure && usable(*exposure.camera_exposure)) return *exposure.camera_exposure;
  return usable(exposure.level) ? exposure.level : 1.0;
}

std::array<double, 3> albedo_prior_level(const std::vector<const Sample*>& inliers, const ModelParams& p,
                                         LightModel model, double albedo_prior) {
  std::array<double, 3> out{NAN, NAN, NAN};
  const double g = model == LightModel::SunGradientSky ? p.g : 0.0;
  std::vector<double> v;
  v.reserve(inliers.size());
  for (int c = 0; c < 3; ++c) {
    v.clear();
    const double k = model == LightModel::SkyOnly ? 0.0 : std::exp(p.log_k[c]);
    for (const Sample* s : inliers) {
      const double denom = effective_vsky(s->v_lit, s->m_lit, g) + s->cos_sun * k;
      const double g_lit = p.indirect && s->has_indirect ? s->g_lit[c] : 0.0;
      const double S = (std::numbers::pi * s->p_lit[c] / albedo_prior - g_lit) / denom;
      if (S > 0 && std::isfinite(S)) v.push_back(S);
    }
    if (v.empty()) continue;
    auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    out[c] = *mid;
  }
  return out;
}

std::array<double, 3> white_balanced(const std::array<double, 3>& S, const std::array<double, 3>& k,
                                     double sun_z) {
  const double z = std::max(0.0, sun_z);
  std::array<double, 3> up{};
  for (int c = 0; c < 3; ++c) up[c] = S[c] * (1 + z * k[c]);
  const double level = luminance(up);
  std::array<double, 3> out{};
  for (int c = 0; c < 3; ++c) out[c] = level / (1 + z * k[c]);
  return out;
}

}  // namespace probeless::estimate_detail
