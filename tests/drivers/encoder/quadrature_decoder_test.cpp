#include "encoder/quadrature_decoder.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace probeless::drivers {
namespace {

constexpr std::int64_t kUs = 1000;

// Synthesises the edges of an encoder moving by `steps` (each +1 or -1
// count), one step every `interval_ns`, from (A, B) = (0, 0).
class EdgeStream {
 public:
  explicit EdgeStream(std::int64_t interval_ns) : interval_(interval_ns) {}
  void step(int dir) {
    // Forward phase order 00 -> 10 -> 11 -> 01: steps from even phases move
    // A when going forward, B when going back, and the opposite from odd ones.
    const bool move_a = (phase_ % 2 == 0) == (dir > 0);
    phase_ = (phase_ + dir + 4) % 4;
    t_ += interval_;
    bool& level = move_a ? a_ : b_;
    level = !level;
    edges.push_back({t_, move_a ? EncoderLine::A : EncoderLine::B, level});
    truth += dir;
  }
  void index_pulse() {
    edges.push_back({t_ + interval_ / 4, EncoderLine::Index, true});
    edges.push_back({t_ + interval_ / 2, EncoderLine::Index, false});
  }
  std::int64_t time() const { return t_; }

  std::vector<EdgeEvent> edges;
  std::int64_t truth = 0;

 private:
  std::int64_t interval_;
  std::int64_t t_ = 0;
  int phase_ = 0;
  bool a_ = false, b_ = false;
};

std::int64_t decode(QuadratureDecoder& d, const std::vector<EdgeEvent>& edges) {
  for (const EdgeEvent& e : edges) d.on_edge(e);
  d.settle(edges.empty() ? 0 : edges.back().t_ns + 1'000'000'000);
  return d.count();
}

TEST(QuadratureDecoder, CountsEveryEdgeOfBothLines) {
  EdgeStream s(100 * kUs);
  for (int i = 0; i < 40; ++i) s.step(+1);  // ten full cycles
  QuadratureDecoder d({});
  EXPECT_EQ(decode(d, s.edges), 40);
  EXPECT_EQ(d.missed_edges(), 0u);
  EXPECT_TRUE(d.certain());
}

TEST(QuadratureDecoder, FollowsReversalsMidCycle) {
  EdgeStream s(100 * kUs);
  QuadratureDecoder d({});
  const int moves[] = {+1, +1, -1, -1, -1, -1, -1, +1, -1, +1, +1, +1};
  std::int64_t expected = 0;
  for (int m : moves) {
    s.step(m);
    expected += m;
    d.on_edge(s.edges.back());
    EXPECT_EQ(d.count(), expected);
  }
  EXPECT_EQ(d.count(), s.truth);
  EXPECT_EQ(d.missed_edges(), 0u);
}

TEST(QuadratureDecoder, ContactBounceShorterThanTheDebounceChangesNothing) {
  EdgeStream clean(200 * kUs);
  std::vector<EdgeEvent> bouncy;
  for (int i = 0; i < 24; ++i) {
    clean.step(i < 16 ? +1 : -1);
    const EdgeEvent e = clean.edges.back();
    // Each edge rings: new level, back, new level again, 5 and 10 us later.
    bouncy.push_back(e);
    bouncy.push_back({e.t_ns + 5 * kUs, e.line, !e.rising});
    bouncy.push_back({e.t_ns + 10 * kUs, e.line, e.rising});
  }
  QuadratureConfig c;
  c.debounce_ns = 50 * kUs;
  QuadratureDecoder d(c);
  EXPECT_EQ(decode(d, bouncy), clean.truth);
  EXPECT_EQ(d.bounces(), 48u);
  EXPECT_EQ(d.missed_edges(), 0u);
  // A glitch that returns to the old level within the debounce is no edge at all.
  QuadratureDecoder g(c);
  g.on_edge({0, EncoderLine::A, true});
  g.on_edge({3 * kUs, EncoderLine::A, false});
  g.settle(kUs * 1000);
  EXPECT_EQ(g.count(), 0);
}

TEST(QuadratureDecoder, ALostEventIsDetectedAndTheIndexRepairsTheCount) {
  constexpr std::int64_t cpr = 400;
  EdgeStream s(100 * kUs);
  for (int i = 0; i < 100; ++i) s.step(+1);
  s.index_pulse();  // the index at count 100
  for (int i = 0; i < 200; ++i) s.step(+1);
  std::vector<EdgeEvent> lossy = s.edges;
  lossy.erase(lossy.begin() + 150);  // one event of the second stretch never arrives
  for (int i = 0; i < 100; ++i) s.step(+1);
  s.index_pulse();  // one revolution after the first: count 500
  lossy.insert(lossy.end(), s.edges.end() - 102, s.edges.end());

  QuadratureConfig c;
  c.counts_per_rev = cpr;
  c.index_count = 100;
  QuadratureDecoder d(c);
  for (std::size_t i = 0; i < lossy.size() - 2; ++i) d.on_edge(lossy[i]);
  EXPECT_EQ(d.missed_edges(), 2u);
  EXPECT_FALSE(d.certain());
  EXPECT_NE(d.count(), s.truth);
  d.on_edge(lossy[lossy.size() - 2]);  // the index rises
  d.on_edge(lossy.back());
  EXPECT_TRUE(d.certain());
  EXPECT_EQ(d.count(), 500);
  EXPECT_EQ(d.index_errors(), 1u);
}

TEST(QuadratureDecoder, AnIndexThatAgreesIsNoError) {
  EdgeStream s(100 * kUs);
  QuadratureConfig c;
  c.counts_per_rev = 80;
  c.index_count = 20;
  for (int rev = 0; rev < 5; ++rev) {
    for (int i = 0; i < 20; ++i) s.step(+1);
    s.index_pulse();
    for (int i = 0; i < 60; ++i) s.step(+1);
  }
  QuadratureDecoder d(c);
  EXPECT_EQ(decode(d, s.edges), 400);
  EXPECT_EQ(d.index_errors(), 0u);
}

TEST(QuadratureDecoder, DegreesUseTheCalibratedOffsetAndDirection) {
  QuadratureConfig c;
  c.counts_per_rev = 360 * 4;
  c.offset_deg = 170;
  EdgeStream s(10 * kUs);
  for (int i = 0; i < 80; ++i) s.step(+1);  // +20 degrees
  QuadratureDecoder d(c);
  decode(d, s.edges);
  EXPECT_NEAR(d.degrees(), -170.0, 1e-9);  // 190 wraps into [-180, 180)
  c.direction = -1;
  QuadratureDecoder r(c);
  decode(r, s.edges);
  EXPECT_NEAR(r.degrees(), 150.0, 1e-9);
}

TEST(QuadratureDecoder, ARandomWalkWithBounceIsTrackedExactly) {
  std::mt19937 rng(14);
  std::bernoulli_distribution forward(0.6), rings(0.3);
  EdgeStream s(300 * kUs);
  std::vector<EdgeEvent> noisy;
  for (int i = 0; i < 5000; ++i) {
    s.step(forward(rng) ? +1 : -1);
    const EdgeEvent e = s.edges.back();
    noisy.push_back(e);
    if (rings(rng)) {
      noisy.push_back({e.t_ns + 7 * kUs, e.line, !e.rising});
      noisy.push_back({e.t_ns + 9 * kUs, e.line, e.rising});
    }
  }
  QuadratureConfig c;
  c.debounce_ns = 40 * kUs;
  QuadratureDecoder d(c);
  EXPECT_EQ(decode(d, noisy), s.truth);
  EXPECT_EQ(d.missed_edges(), 0u);
}

TEST(CounterUnwrapper, CrossesTheWrapBothWays) {
  CounterUnwrapper u(16);
  EXPECT_EQ(u.update(65530), 65530);
  EXPECT_EQ(u.update(5), 65541);             // +11 across the wrap
  EXPECT_EQ(u.update(65533), 65533);         // -8 back across it
  EXPECT_EQ(u.update(0x1'0000 + 2), 65538);  // bits above the counter's are ignored
  EXPECT_THROW(CounterUnwrapper(1), std::invalid_argument);
}

}  // namespace
}  // namespace probeless::drivers
