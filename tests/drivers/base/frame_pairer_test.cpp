#include "base/frame_pairer.hpp"

#include <gtest/gtest.h>

#include <random>
#include <set>

namespace probeless::drivers {
namespace {

constexpr std::int64_t kPeriod = 40'000'000;    // 25 Hz
constexpr std::int64_t kTolerance = 1'000'000;  // 1 ms

// Two cameras triggered together: frame k of each is stamped k * period plus a
// jitter of up to 0.4 ms; the right camera misses the frames in `right_missing`,
// the left one those in `left_missing`. Frames carry k, so a mispairing shows.
struct PairingRun {
  std::vector<std::pair<int, int>> pairs;
  std::uint64_t unpaired = 0;
};

PairingRun run_cameras(int frames, const std::set<int>& left_missing, const std::set<int>& right_missing,
                       unsigned seed) {
  FramePairer<int> pairer(kTolerance, 4);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::int64_t> jitter(-400'000, 400'000);
  std::bernoulli_distribution right_first(0.5);
  PairingRun r;
  auto push = [&](Side side, int k) {
    if ((side == Side::Left ? left_missing : right_missing).count(k)) return;
    if (auto p = pairer.push(side, k * kPeriod + jitter(rng), k)) r.pairs.push_back(*p);
  };
  for (int k = 0; k < frames; ++k) {
    const bool swap = right_first(rng);  // either camera's frame may arrive first
    push(swap ? Side::Right : Side::Left, k);
    push(swap ? Side::Left : Side::Right, k);
  }
  r.unpaired = pairer.unpaired();
  return r;
}

TEST(FramePairer, PairsEverySynchronisedFrame) {
  const PairingRun r = run_cameras(500, {}, {}, 1);
  ASSERT_EQ(r.pairs.size(), 500u);
  for (const auto& [l, rr] : r.pairs) EXPECT_EQ(l, rr);
  EXPECT_EQ(r.unpaired, 0u);
}

TEST(FramePairer, MissingFramesAreCountedAndNeverMispaired) {
  const std::set<int> left_missing = {7, 8, 100, 101, 102, 103, 104, 105};
  const std::set<int> right_missing = {3, 50, 51, 300};
  const PairingRun r = run_cameras(400, left_missing, right_missing, 2);
  for (const auto& [l, rr] : r.pairs) ASSERT_EQ(l, rr) << "mispaired";
  EXPECT_EQ(r.pairs.size(), 400u - left_missing.size() - right_missing.size());
  // Every frame that lost its mate is counted once.
  EXPECT_EQ(r.unpaired, left_missing.size() + right_missing.size());
}

TEST(FramePairer, AnOffsetBeyondTheToleranceNeverPairs) {
  FramePairer<int> pairer(kTolerance, 4);
  for (int k = 0; k < 20; ++k) {
    EXPECT_FALSE(pairer.push(Side::Left, k * kPeriod, k));
    EXPECT_FALSE(pairer.push(Side::Right, k * kPeriod + kTolerance + 1, k));
  }
  EXPECT_GE(pairer.unpaired(), 30u);
  EXPECT_TRUE(pairer.push(Side::Left, 20 * kPeriod, 20) == std::nullopt);
  EXPECT_TRUE(pairer.push(Side::Right, 20 * kPeriod + kTolerance, 20));  // exactly at the tolerance pairs
}

TEST(FramePairer, ADeadCameraLeavesABoundedQueue) {
  FramePairer<int> pairer(kTolerance, 4);
  for (int k = 0; k < 100; ++k) pairer.push(Side::Left, k * kPeriod, k);
  EXPECT_EQ(pairer.waiting(Side::Left), 4u);
  EXPECT_EQ(pairer.unpaired(), 96u);
}

}  // namespace
}  // namespace probeless::drivers
