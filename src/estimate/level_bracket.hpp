// G's level bracket: the uncertainty of k when the lines' own level is doubtful.
//
// With G held at an albedo's fixed level, k at that level and k at the largest
// level the data plausibly allow -- the lines' own, at most the one where G is
// max_indirect_share of every sample's shadowed light, the doubt check's bound
// -- bracket k (winter-low-sun: red k -21 % at the prior's level, +90 % at the
// lines'). Which end the evidence supports is weighed by BIC, as between the
// other models: with w the lines' weight and d = k_other / k_fixed - 1, the
// second moment of the two-level mixture about the published fixed-level k is
// w d^2. Lines that fit no better than the fixed level leave a narrow sigma;
// lines that fit clearly better (a wrong albedo prior) put the published
// +-2 sigma beyond the other end. It was (d / 2)^2 whatever the evidence,
// which put the error at 0.05-0.3 sigma on agc-gusty and wet-glossy-square.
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

// k's squared relative sigma from the bracket: w_lines (k_other / k_fixed - 1)^2
// per channel, k_other = min(lines' k, cap_k) where cap_k is positive (the
// k at max_indirect_share), else the lines' k. As a share of k (linear:
// ratio_uncertainty is k's sigma).
std::array<double, 3> level_bracket_var(const std::array<double, 3>& lines_log_k,
                                        const std::array<double, 3>& fixed_log_k,
                                        const std::array<double, 3>& cap_k, double w_lines);

}  // namespace probeless::estimate_detail
