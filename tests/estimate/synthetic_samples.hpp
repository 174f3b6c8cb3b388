// Shadow samples generated from a known light, for the estimator's tests.
#pragma once

#include "probeless/estimate.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace probeless::test {

struct SyntheticLight {
  Rgb sky{0.6, 0.7, 0.8};  // S: camera units (white surface with irradiance E shows E / pi)
  Rgb k{2.8, 2.5, 2.1};    // U / S
  double gradient = 0;     // L(d) = L0 (1 + g (d_z - 2/3))
  // The sky the occluder hides from a shadow (the sky around the sun) is
  // (1 + circumsolar) x as bright as the sky's mean (a clear sky's aureole).
  double circumsolar = 0;
  cv::Vec3d sun{0.6747, -0.4036, 0.6179};
};

struct SyntheticOptions {
  int count = 1500;
  double noise = 0.01;              // relative (multiplicative) pixel noise, 1 sigma
  bool indirect = false;            // add interreflected light G and report it
  bool report_indirect = true;      // false: G is in the pixels but not in the samples (bias test)
  bool phantom_indirect = false;    // true: G is reported but not in the pixels (a scene without it)
  double indirect_fraction = 0.15;  // G relative to the direct sky + sun on a lit neighbour
  bool moments = true;
  double hidden_fraction = 0.1;             // the occluder hides up to this share of the lit pixel's sky
  double moment_lo = 0.4, moment_hi = 0.7;  // M / V range
  double exposure = 1.0;                    // scales every pixel (and G)
  double albedo_lo = 0.1, albedo_hi = 0.6;
  Rgb albedo_tint{1, 1, 1};  // per-channel factor on the albedo (a coloured ground)
  unsigned seed = 1234;
};

inline std::vector<ShadowSample> make_samples(const SyntheticLight& L, const SyntheticOptions& o) {
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> U01(0, 1);
  std::normal_distribution<double> N01(0, 1);
  // Pixel positions from their own generator (the light's samples stay as they were):
  // spread over a VGA image, so each sample is its own error cell.
  std::mt19937 pos_rng(o.seed ^ 0x9e3779b9u);
  std::uniform_int_distribution<int> px(0, 639), py(0, 479);
  std::vector<ShadowSample> out;
  const cv::Vec3d s = L.sun / cv::norm(L.sun);
  while (static_cast<int>(out.size()) < o.count) {
    // Random normal in the upper hemisphere facing the sun enough.
    cv::Vec3d n(N01(rng), N01(rng), std::abs(N01(rng)) + 0.3);
    n /= cv::norm(n);
    const double cs = n.dot(s);
    if (cs < 0.15) continue;
    ShadowSample smp;
    const double v = 0.3 + 0.7 * U01(rng);
    const double v_shadow = v * (1 - o.hidden_fraction * (1 - U01(rng)));  // the occluder hides a little sky
    const double u = o.moment_lo + (o.moment_hi - o.moment_lo) * U01(rng);
    const double m = u * v, m_shadow = u * v_shadow;
    for (int c = 0; c < 3; ++c) {
      const double rho = (o.albedo_lo + (o.albedo_hi - o.albedo_lo) * U01(rng)) * o.albedo_tint[c];
      const double S = L.sky[c] * o.exposure, Usun = L.k[c] * S;
      const double veff_l = v + L.gradient * (m - 2.0 / 3.0 * v);
      const double veff_s =
          v_shadow + L.gradient * (m_shadow - 2.0 / 3.0 * v_shadow) - L.circumsolar * (v - v_shadow);
      const double G = o.indirect || o.phantom_indirect ? o.indirect_fraction * (S + Usun * 0.5) : 0.0;
      const double g_l = G, g_s = G * 0.95;
      const double in_pixels = o.phantom_indirect ? 0.0 : 1.0;
      const double lit = rho / std::numbers::pi * (S * veff_l + cs * Usun + in_pixels * g_l);
      const double sh = rho / std::numbers::pi * (S * veff_s + in_pixels * g_s);
      smp.lit[c] = static_cast<float>(lit * (1 + o.noise * N01(rng)));
      smp.shadow[c] = static_cast<float>(sh * (1 + o.noise * N01(rng)));
      if ((o.indirect && o.report_indirect) || o.phantom_indirect) {
        smp.indirect_lit[c] = static_cast<float>(g_l);
        smp.indirect_shadowed[c] = static_cast<float>(g_s);
      }
    }
    smp.normal_world =
        cv::Vec3f(static_cast<float>(n[0]), static_cast<float>(n[1]), static_cast<float>(n[2]));
    smp.x = px(pos_rng);
    smp.y = py(pos_rng);
    smp.vsky_lit = static_cast<float>(v);
    smp.vsky_shadowed = static_cast<float>(v_shadow);
    if (o.moments) {
      smp.sky_moment_lit = static_cast<float>(m);
      smp.sky_moment_shadowed = static_cast<float>(m_shadow);
    }
    out.push_back(smp);
  }
  return out;
}

inline SunInput sun_input(const SyntheticLight& L) {
  SunInput sun;
  sun.direction_enu = L.sun / cv::norm(L.sun);
  sun.above_horizon = sun.direction_enu[2] > 0;
  sun.elevation_deg = std::asin(sun.direction_enu[2]) * 180 / std::numbers::pi;
  return sun;
}

inline TimePoint at_seconds(double s) {
  return TimePoint{} + std::chrono::nanoseconds(static_cast<std::int64_t>(s * 1e9)) +
         std::chrono::hours(24 * 365 * 54);
}

}  // namespace probeless::test
