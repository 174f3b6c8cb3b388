// Hough accumulators of the estimator.
//
// Ratio vote (no indirect light): per channel a 1-D histogram over log k,
// k in [k_min, k_max], `ratio_bins` equal bins in log k (so the resolution is
// relative: 256 bins over [0.02, 200] are 3.6 % wide). Each sample adds weight
// 1 split linearly between the two nearest bin centres.
//
// Line vote (indirect light known): per channel a 2-D histogram over
// (log k, log S). A sample's equation S (a + b k) = c (a = P_sh V_l - P_sun V_s,
// b = P_sh n.s, c = P_sun G_s - P_sh G_l) is a curve in that plane; for each
// k bin centre the sample votes for the S bin of S = c / (a + b k).
#pragma once

#include "sample_model.hpp"

#include <vector>

namespace probeless::estimate_detail {

// Equal bins in log x over [lo, hi].
struct LogAxis {
  double log_lo = 0, log_hi = 1;
  int bins = 1;
  LogAxis() = default;
  LogAxis(double lo, double hi, int n) : log_lo(std::log(lo)), log_hi(std::log(hi)), bins(n) {}
  double width() const { return (log_hi - log_lo) / bins; }
  // Continuous bin coordinate: bin i covers [i, i + 1), its centre is i + 0.5.
  double coordinate(double x) const { return (std::log(x) - log_lo) / width(); }
  double centre(double coord) const { return std::exp(log_lo + coord * width()); }
};

// One histogram per channel, stored flat: [channel][bin] or [channel][k][s].
struct Histograms {
  int per_channel = 0;
  std::vector<float> bins;  // 3 * per_channel
  void clear(int n) {
    per_channel = n;
    bins.assign(static_cast<std::size_t>(3 * n), 0.0f);
  }
  void add_scaled(const Histograms& other, float w);
  float* channel(int c) { return bins.data() + static_cast<std::size_t>(c) * per_channel; }
  const float* channel(int c) const { return bins.data() + static_cast<std::size_t>(c) * per_channel; }
};

void vote_ratio(const std::vector<Sample>& samples, const LogAxis& k_axis, Histograms& h);
void vote_lines(const std::vector<Sample>& samples, const LogAxis& k_axis, const LogAxis& s_axis,
                Histograms& h);

struct Peak {
  bool found = false;
  double k = NAN, s = NAN;  // s only for the 2-D vote
  double support = 0;       // histogram mass within +-1 bin of the peak
};

// Strongest peak after a 1-2-1 smoothing, with sub-bin (parabolic) position.
Peak find_peak_1d(const float* h, const LogAxis& axis);
Peak find_peak_2d(const float* h, const LogAxis& k_axis, const LogAxis& s_axis);

}  // namespace probeless::estimate_detail
