// The published confidence of an estimate, in [0, 1]: one scale for sun and
// sky-only estimates (docs/protocol.md, "Confidence").
#pragma once

#include "sample_model.hpp"

#include "probeless/illumination.hpp"

#include <array>
#include <cstddef>
#include <vector>

namespace probeless::estimate_detail {

// The relative uncertainty a renderer cares about: the mean over the channels
// of the published sigma_k / k (every term: the filter's, the systematic ones
// and G's level bracket). Infinite where k is not positive and finite.
double relative_sigma(const std::array<double, 3>& k, const std::array<double, 3>& sigma_k);

// A sun estimate: support (weighted inliers / weighted candidates) x enough
// independent measurements (full from 4 x min_inliers) x precision
// exp(-relative_sigma / kConfidenceSigmaScale): monotone in each, and steady
// while the evidence is (no factor decays with time). The measurements are
// the distinct image cells among the inliers (distinct_cells), not the
// pixels: the pixels of one cell share their V_sky and normal errors, so 400
// inliers from a dozen cells are a dozen measurements of a shared bias (the
// BICs and the fit's sigma count cells for the same reason).
// kConfidenceSigmaScale = 0.25: k known to 10 % gives 0.67, to 25 % 1/e, to 50 % 0.14.
inline constexpr double kConfidenceSigmaScale = 0.25;
double estimate_confidence(double support, std::size_t independent, int min_inliers, double relative_sigma);

// Distinct image cells (Sample::cell) among the samples: the independent
// measurements they are worth.
std::size_t distinct_cells(const std::vector<const Sample*>& samples);

// A sky-only estimate, on the same scale: a "no sun" decided by the evidence
// (kDecidedNoSunConfidence) ranks with a sun known to ~17 %; "unknown" (no
// evidence yet either way, kUnknownSunConfidence) below any sun estimate
// known to 60 % or better, so a renderer gating on confidence keeps a good
// sun fit over it. A level held from the last estimate instead of measured
// on this frame halves either.
inline constexpr double kDecidedNoSunConfidence = 0.5;
inline constexpr double kUnknownSunConfidence = 0.08;
double sky_only_confidence(SunPresence presence, bool level_measured);

}  // namespace probeless::estimate_detail
