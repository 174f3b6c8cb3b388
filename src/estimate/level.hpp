// The absolute level of the estimate.
//
// The shadow/lit ratio fixes k = E_sun_perp / E_sky_up but not the level. Two
// ways fix it, both in camera units relative to the exposure level:
// - the albedo prior: a lit pixel is P_sun = rho/pi (S Veff_l + (n.s) k S + G_l);
//   with rho = albedo_prior, S_i = (pi P_sun / rho - G_l) / (Veff_l + (n.s) k) and
//   the level is the median over the inliers. Since P_sun follows the camera's
//   exposure, so does S: auto-gain lowering the image by 10 % lowers S by 10 %.
// - the intersection of the indirect-light lines (refine.hpp), when G is known.
// White balance (the paper's normalisation): the camera is white-balanced, so a
// white up-facing surface must render grey: per channel E_up = S (1 + s_z k) is
// set to the luminance of the estimated E_up, S_c = E_up / (1 + s_z k_c).
#pragma once

#include "refine.hpp"

namespace probeless::estimate_detail {

// Rec. 709 luminance weights.
inline double luminance(const std::array<double, 3>& v) {
  return 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2];
}

// The exposure level the frame's values are divided by (and the published
// level multiplied by): the camera's relative exposure when its metadata gives
// one, else the image's own level, else 1 (a fixed exposure). Values of frames
// at different gains then combine in the same units either way; with the
// metadata a change of the light (a cloud) stays in S instead of being taken
// for the camera's gain by the image's median.
double exposure_level(const ExposureInput& exposure);

// Median albedo-prior level S per channel (relative to the exposure level).
std::array<double, 3> albedo_prior_level(const std::vector<const Sample*>& inliers, const ModelParams& p,
                                         LightModel model, double albedo_prior);

// Applies the white-balance normalisation to S given k and the sun's z.
std::array<double, 3> white_balanced(const std::array<double, 3>& S, const std::array<double, 3>& k,
                                     double sun_z);

}  // namespace probeless::estimate_detail
