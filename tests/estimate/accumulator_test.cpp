// The line vote and its peak against plain transcriptions of their
// definitions: the vote (every k bin centre's S binned through its log) on
// samples whose curves leave the S axis on both sides, so the range test
// before the log drops no vote and adds none; the peak (every bin's
// smoothing through a bounds-checked read) inside and at the edges.
#include "estimate/accumulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace probeless::estimate_detail {
namespace {

void reference_vote_lines(const std::vector<Sample>& samples, const LogAxis& k_axis, const LogAxis& s_axis,
                          Histograms& h) {
  const int nk = k_axis.bins, ns = s_axis.bins;
  for (const Sample& s : samples) {
    if (!s.has_indirect) continue;
    for (int c = 0; c < 3; ++c) {
      const double a = s.p_shadow[c] * s.v_lit - s.p_lit[c] * s.v_shadow;
      const double b = s.p_shadow[c] * s.cos_sun;
      const double rhs = s.p_lit[c] * s.g_shadow[c] - s.p_shadow[c] * s.g_lit[c];
      for (int j = 0; j < nk; ++j) {
        const double S = rhs / (a + b * k_axis.centre(j + 0.5));
        if (!(S > 0) || !std::isfinite(S)) continue;
        const double u = s_axis.coordinate(S);
        if (u >= 0 && u < ns) h.channel(c)[j * ns + static_cast<int>(u)] += 1.0f;
      }
    }
  }
}

// find_peak_2d as it was written first: every bin's smoothing through a
// bounds-checked read, out-of-range terms included as 0.
Peak reference_peak_2d(const float* h, const LogAxis& k_axis, const LogAxis& s_axis) {
  const int nk = k_axis.bins, ns = s_axis.bins;
  auto at = [&](int j, int i) {
    return j >= 0 && j < nk && i >= 0 && i < ns ? static_cast<double>(h[j * ns + i]) : 0.0;
  };
  auto smooth = [&](int j, int i) {
    double v = 0;
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) v += (2 - std::abs(dj)) * (2 - std::abs(di)) * at(j + dj, i + di);
    return v / 16.0;
  };
  int bj = -1, bi = -1;
  double best_v = 0;
  for (int j = 0; j < nk; ++j)
    for (int i = 0; i < ns; ++i)
      if (h[j * ns + i] > 0 && smooth(j, i) > best_v) best_v = smooth(j, i), bj = j, bi = i;
  Peak p;
  if (bj < 0) return p;
  p.found = true;
  const auto offset = [](double a, double b, double c) {
    const double d = a - 2 * b + c;
    return d < 0 ? std::clamp(0.5 * (a - c) / d, -0.5, 0.5) : 0.0;
  };
  p.k = k_axis.centre(bj + 0.5 + offset(smooth(bj - 1, bi), smooth(bj, bi), smooth(bj + 1, bi)));
  p.s = s_axis.centre(bi + 0.5 + offset(smooth(bj, bi - 1), smooth(bj, bi), smooth(bj, bi + 1)));
  for (int dj = -1; dj <= 1; ++dj)
    for (int di = -1; di <= 1; ++di) p.support += at(bj + dj, bi + di);
  return p;
}

TEST(Accumulator, LinePeakEqualsItsDefinitionInsideAndAtTheEdges) {
  // Random histograms (with the slightly negative bins a forgotten frame's
  // subtraction leaves), and a peak in each corner, on each edge and inside:
  // the peak, its sub-bin offsets and its support are the definition's to the bit.
  const LogAxis k_axis(0.02, 200, 12), s_axis(1e-2, 1e3, 10);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> U(-0.01f, 1.0f);
  std::vector<std::vector<float>> cases;
  for (int r = 0; r < 20; ++r) {
    std::vector<float> h(120);
    for (float& v : h) v = U(rng);
    cases.push_back(h);
  }
  for (const int j : {0, 5, 11})
    for (const int i : {0, 4, 9}) {
      std::vector<float> h(120, 0.0f);
      h[static_cast<std::size_t>(j * 10 + i)] = 3.0f;
      if (j + 1 < 12) h[static_cast<std::size_t>((j + 1) * 10 + i)] = 1.0f;
      if (i > 0) h[static_cast<std::size_t>(j * 10 + i - 1)] = 2.0f;
      cases.push_back(h);
    }
  cases.emplace_back(120, 0.0f);  // no peak
  int found = 0;
  for (const auto& h : cases) {
    const Peak fast = find_peak_2d(h.data(), k_axis, s_axis);
    const Peak ref = reference_peak_2d(h.data(), k_axis, s_axis);
    ASSERT_EQ(fast.found, ref.found);
    if (!ref.found) continue;
    ++found;
    EXPECT_EQ(fast.k, ref.k);
    EXPECT_EQ(fast.s, ref.s);
    EXPECT_EQ(fast.support, ref.support);
  }
  EXPECT_EQ(found, 29);
}

TEST(Accumulator, LineVoteEqualsItsDefinitionAcrossTheAxisEnds) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> log_u(-7, 4);
  std::uniform_real_distribution<double> v(0.3, 1.0), cs(0.2, 1.0);
  std::vector<Sample> samples(400);
  for (Sample& s : samples) {
    s.has_indirect = true;
    s.v_lit = v(rng);
    s.v_shadow = 0.9 * s.v_lit;
    s.cos_sun = cs(rng);
    for (int c = 0; c < 3; ++c) {
      s.p_lit[c] = std::exp(log_u(rng));
      s.p_shadow[c] = std::exp(log_u(rng));
      s.g_lit[c] = std::exp(log_u(rng));
      s.g_shadow[c] = std::exp(log_u(rng));
    }
  }
  const LogAxis k_axis(0.02, 200, 96), s_axis(1e-2, 1e3, 96);
  Histograms fast, reference;
  fast.clear(96 * 96);
  reference.clear(96 * 96);
  vote_lines(samples, k_axis, s_axis, fast);
  reference_vote_lines(samples, k_axis, s_axis, reference);
  double mass = 0;
  for (float x : reference.bins) mass += x;
  EXPECT_GT(mass, 1000);  // the curves cross the axis: a comparison of something
  EXPECT_EQ(fast.bins, reference.bins);
}

TEST(Accumulator, LineVoteKeepsAnSJustInsideTheAxis) {
  // One sample whose S at every k is the axis' lower end, scaled: a = 0, so S = rhs / (b k).
  const LogAxis k_axis(0.02, 200, 8), s_axis(1e-2, 1e3, 8);
  for (const double scale : {1 + 1e-12, 1 - 1e-12, 1 + 1e-6, 1 - 1e-6}) {
    Sample s;
    s.has_indirect = true;
    s.v_lit = s.v_shadow = 0.5;
    s.cos_sun = 1;
    Histograms fast, reference;
    fast.clear(64);
    reference.clear(64);
    for (int c = 0; c < 3; ++c) {
      s.p_lit[c] = s.p_shadow[c] = 1;  // a = 0, b = 1
      s.g_lit[c] = 0;
      s.g_shadow[c] = 1e-2 * scale * k_axis.centre(0.5);  // S(k_0) = 1e-2 * scale
    }
    vote_lines({s}, k_axis, s_axis, fast);
    reference_vote_lines({s}, k_axis, s_axis, reference);
    EXPECT_EQ(fast.bins, reference.bins) << scale;
  }
}

}  // namespace
}  // namespace probeless::estimate_detail
