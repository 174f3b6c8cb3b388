// The line vote against a plain transcription of its definition (every k bin
// centre's S binned through its log), on samples whose curves leave the S axis
// on both sides: the range test before the log drops no vote and adds none.
#include "estimate/accumulator.hpp"

#include <gtest/gtest.h>

#include <random>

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
