#include "encoder/encoder_angles.hpp"

#include "encoder/gpiod_edge_reader.hpp"

#include <gtest/gtest.h>

#include <condition_variable>
#include <deque>
#include <thread>

namespace probeless::drivers {
namespace {

// Edges handed over by the test, as the kernel would deliver them.
class ScriptedEdges : public EdgeReader {
 public:
  explicit ScriptedEdges(std::map<unsigned, bool> levels) : levels_(std::move(levels)) {}
  std::map<unsigned, bool> initial_levels() const override { return levels_; }
  std::vector<LineEdge> wait(std::chrono::milliseconds timeout) override {
    std::unique_lock lock(mutex_);
    cv_.wait_for(lock, timeout, [&] { return !pending_.empty(); });
    std::vector<LineEdge> out(pending_.begin(), pending_.end());
    pending_.clear();
    ++waits_;
    waited_.notify_all();
    return out;
  }
  std::string describe() const override { return "script"; }

  void push(std::vector<LineEdge> edges) {
    std::lock_guard lock(mutex_);
    pending_.insert(pending_.end(), edges.begin(), edges.end());
    cv_.notify_all();
  }
  // Returns once the reader has taken everything pushed and read again.
  void drain() {
    std::unique_lock lock(mutex_);
    const int target = waits_ + 2;
    waited_.wait(lock, [&] { return waits_ >= target && pending_.empty(); });
  }

 private:
  std::map<unsigned, bool> levels_;
  std::mutex mutex_;
  std::condition_variable cv_, waited_;
  std::deque<LineEdge> pending_;
  int waits_ = 0;
};

// Edges for `steps` forward counts on lines a, b starting from (0, 0).
std::vector<LineEdge> forward(unsigned a, unsigned b, int steps, std::int64_t t0) {
  std::vector<LineEdge> e;
  bool la = false, lb = false;
  for (int i = 0; i < steps; ++i) {
    const bool move_a = i % 2 == 0;  // 00 -> 10 -> 11 -> 01 -> 00
    bool& l = move_a ? la : lb;
    l = !l;
    e.push_back({move_a ? a : b, l, t0 + i * 1000});
  }
  return e;
}

TEST(EncoderAngles, PanAndTiltFollowTheirOwnLines) {
  auto reader = std::make_unique<ScriptedEdges>(std::map<unsigned, bool>{});
  ScriptedEdges& edges = *reader;
  EncoderAxis pan{4, 5, std::nullopt, {}}, tilt{6, 7, std::nullopt, {}};
  pan.decoder.counts_per_rev = 400;  // 0.9 degrees a count
  tilt.decoder.counts_per_rev = 400;
  tilt.decoder.offset_deg = -10;
  EncoderAngles angles(std::move(reader), pan, tilt);
  edges.push(forward(4, 5, 40, 0));   // pan +36 degrees
  edges.push(forward(6, 7, 20, 50));  // tilt +18 degrees
  edges.drain();
  const std::optional<AngleSample> s = angles.latest();
  ASSERT_TRUE(s);
  ASSERT_TRUE(s->pan_deg && s->tilt_deg);
  EXPECT_NEAR(*s->pan_deg, 36.0, 1e-9);
  EXPECT_NEAR(*s->tilt_deg, 8.0, 1e-9);
  EXPECT_LT(std::abs(seconds_between(s->t, std::chrono::time_point_cast<std::chrono::nanoseconds>(
                                               std::chrono::system_clock::now()))),
            5.0);
}

TEST(EncoderAngles, AnAxisWithMissedEdgesReadsAsAbsent) {
  auto reader = std::make_unique<ScriptedEdges>(std::map<unsigned, bool>{});
  ScriptedEdges& edges = *reader;
  EncoderAngles angles(std::move(reader), EncoderAxis{0, 1, std::nullopt, {}}, std::nullopt);
  edges.push({{0, true, 0}, {0, true, 1000}});  // A rose twice: its fall was lost
  edges.drain();
  const auto s = angles.latest();
  ASSERT_TRUE(s);
  EXPECT_FALSE(s->pan_deg);
  EXPECT_FALSE(s->tilt_deg);
  EXPECT_EQ(angles.missed_edges(), 2u);
}

TEST(GpiodEdgeReader, AMissingChipIsAClearError) {
  try {
    GpiodEdgeReader reader("gpiochip-none", {0, 1});
    FAIL() << "opened";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("GPIO chip gpiochip-none"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace probeless::drivers
