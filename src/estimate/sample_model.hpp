// One screened shadow sample in the form the estimator's equations use, and
// the model's predicted shadow/lit ratio.
//
// Per channel, with S = c E_sky_up and U = c E_sun_perp in camera units and k = U / S:
//   lit:      P_sun    = rho/pi (S Veff_l + (n.s) U + G_l)
//   shadowed: P_shadow = rho/pi (S Veff_s + G_s)
// so the albedo rho cancels in r = P_shadow / P_sun:
//   r_pred = (S Veff_s + G_s) / (S Veff_l + (n.s) k S + G_l)
// Without indirect light (G = 0) S cancels as well and r fixes k alone:
//   k = (Veff_s - r Veff_l) / (r (n.s))      (= V (1 - r) / (r n.s) for V_s = V_l).
// Sky models: Veff = V + g (M - (2/3) V) with the sample's elevation moment M
// (g = 0: the uniform sky), and for the shadowed pixel the sky the moving
// occluder hides from it, H = V_l - V_s, weighted by a circumsolar excess h:
// Veff_s - h H. The occluder stands between the pixel and the sun, so the sky
// it hides is the sky around the sun, which on a clear day is brighter than
// the average sky by (1 + h) (docs/estimator.md, "Model selection"). Values are divided by the frame's
// exposure level, so S is relative to the exposure and evidence of different frames combines.
#pragma once

#include "probeless/estimate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace probeless::estimate_detail {

struct Sample {
  double cos_sun = 0;  // n.s > 0
  double v_lit = 1, v_shadow = 1;
  double hidden = NAN;  // the sky the moving object hides (ShadowSample::hidden_sky); NaN: V_lit - V_shadow
  double m_lit = 2.0 / 3.0, m_shadow = 2.0 / 3.0;  // sky moments (2/3 V when unknown)
  bool has_moment = false;
  bool has_indirect = false;
  std::array<double, 3> p_lit{}, p_shadow{};  // divided by the exposure level
  std::array<double, 3> g_lit{}, g_shadow{};  // divided by the exposure level; 0 without G
  double log_ratio[3] = {0, 0, 0};            // log(P_shadow / P_sun)
  double weight = 1;                          // temporal weight (set when combined)
  // Image cell of correlation_px x correlation_px pixels the sample lies in:
  // samples of one cell share their errors (stereo V and normals are smooth
  // over a block; one pixel keeps its V error from frame to frame), so the
  // uncertainty treats a cell, not a sample, as one independent measurement.
  std::int32_t cell = 0;
};

// Why a sample was screened out (counted per frame), with its name in the
// counts' description. One list: the enum, kRejectKinds and to_string all come
// from it, so a reason cannot be added without its name or its count slot.
#define PROBELESS_REJECT_REASONS(X) \
  X(None, "usable")                 \
  X(NonFinite, "non-finite")        \
  X(BadNormal, "bad normal")        \
  X(Grazing, "grazing sun")         \
  X(LowSky, "low sky view")         \
  X(Dark, "black")                  \
  X(Saturated, "saturated")         \
  X(RatioOutOfRange, "ratio out of range")

#define PROBELESS_REJECT_ENUM(id, name) id,
enum class Reject { PROBELESS_REJECT_REASONS(PROBELESS_REJECT_ENUM) };
#undef PROBELESS_REJECT_ENUM
#define PROBELESS_REJECT_ONE(id, name) +1
inline constexpr std::size_t kRejectKinds = 0 PROBELESS_REJECT_REASONS(PROBELESS_REJECT_ONE);
#undef PROBELESS_REJECT_ONE
const char* to_string(Reject r);

// One frame's screening: samples seen, used, and rejected per reason.
struct ScreenCounts {
  std::int64_t total = 0, used = 0;
  std::array<std::int64_t, kRejectKinds> rejected{};
  void count(Reject r) { ++rejected[static_cast<std::size_t>(r)]; }
  std::int64_t of(Reject r) const { return rejected[static_cast<std::size_t>(r)]; }
  // "N samples, none usable (reason n, ...)": the reasons with a count.
  std::string describe() const;
};

// Screens one input sample; returns the reason when it cannot be used.
Reject prepare_sample(const ShadowSample& in, const cv::Vec3d& sun_enu, double exposure_level,
                      const EstimatorConfig& config, Sample& out);

// Effective sky view factor of the gradient model.
template <typename T>
T effective_vsky(double v, double m, const T& g) {
  return T(v) + g * T(m - (2.0 / 3.0) * v);
}

// Sky the moving occluder hides from the shadowed pixel (cosine-weighted view
// factor, >= 0).
inline double hidden_sky(const Sample& s) {
  return std::isfinite(s.hidden) ? s.hidden : std::max(0.0, s.v_lit - s.v_shadow);
}

// k of one channel from the ratio alone (G ignored, uniform sky); NaN if <= 0.
double ratio_k(const Sample& s, int c);

}  // namespace probeless::estimate_detail
