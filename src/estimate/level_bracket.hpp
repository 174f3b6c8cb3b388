// G's level bracket: the uncertainty of k when the lines' own level is doubtful.
//
// With G held at an albedo's fixed level, k at that level and k at the largest
// level the data plausibly allow -- the lines' own, at most the one where G is
// max_indirect_share of every sample's shadowed light, the doubt check's bound
// -- bracket k (winter-low-sun: red k -21 % at the prior's level, +90 % at the
// lines'). Which end the evidence supports is weighed by BIC, as between the
// other models, and the published log k is the two-level mixture's mean with
// its variance (attempt_choice.hpp, mix_log_k). The cap makes the lines' end
// continuous at the doubt check's share bound: lines just inside it and lines
// just beyond it give nearly the same end.
#pragma once

#include "sample_model.hpp"

#include <array>
#include <vector>

namespace probeless::estimate_detail {

// Median k per channel over the samples with G if G were the share h of
// every sample's shadowed light: G_s / S = V_s h / (1 - h), G_l / S in G's
// own lit/shadow proportion, and k = ((V_s + G_s/S) / r - V_l - G_l/S) / (n.s)
// from r = P_shadow / P_lit. NaN where no sample carries G, or h not in (0, 1).
std::array<double, 3> k_at_indirect_share(const std::vector<const Sample*>& samples, double h);

// The lines' log k moved to the nearest level the data plausibly allow:
// min(lines' k, cap_k) per channel where cap_k is positive (the k at
// max_indirect_share), else the lines' own. The lines' end of the bracket.
std::array<double, 3> plausible_line_log_k(const std::array<double, 3>& lines_log_k,
                                           const std::array<double, 3>& cap_k);

// The variance of log k from the albedo a fixed level rests on, per channel.
// At a fixed level S = median (pi P_lit / albedo - G_lit) / (V + (n.s) k), so
// G / S scales with the albedo, and from k = ((V_s + G_s/S) / r - V_l -
// G_l/S) / (n.s) the part of k that G adds does too: d log k / d log albedo =
// 1 - k_without_G / k = 1 - exp(-shift), shift = log k with G minus log k
// without it (the shift the samples' k_without_indirect measures). Returns (albedo_log_sigma (1 -
// exp(-shift)))^2: zero where G moves k by nothing, the albedo's whole spread where G claims all of k.
std::array<double, 3> albedo_level_var(const std::array<double, 3>& g_shift_log_k, double albedo_log_sigma);

// Median k per channel over the samples with G as if there were no G (the
// paper's ratio model): k = (V_s / r - V_l) / (n.s). NaN without samples.
std::array<double, 3> k_without_indirect(const std::vector<const Sample*>& samples);

}  // namespace probeless::estimate_detail
