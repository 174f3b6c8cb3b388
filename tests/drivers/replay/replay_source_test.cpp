#include "replay/replay_source.hpp"

#include "drivers/fake_clock.hpp"
#include "drivers/tiny_recording.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <fstream>

namespace probeless {
namespace {

using namespace std::chrono_literals;
using drivers::ReplayOptions;
using drivers::ReplaySource;

struct ReplayTest : ::testing::Test {
  test::TempDir tmp;
  std::filesystem::path dir = tmp.path() / "rec";
  std::shared_ptr<test::FakePacingClock> clock = std::make_shared<test::FakePacingClock>();
};

TEST_F(ReplayTest, DeliversEveryFrameInOrderThenFinishes) {
  test::write_tiny_recording(dir, 4);
  ReplaySource src(dir, ReplayOptions{}, clock);
  EXPECT_EQ(src.state(), SourceState::Replay);
  EXPECT_EQ(src.rig().camera.width, 8);
  for (int i = 0; i < 4; ++i) {
    auto f = src.next();
    ASSERT_TRUE(f);
    EXPECT_EQ(f->index, i);
    EXPECT_EQ(f->left.cols, 8);
    EXPECT_EQ(f->left.at<cv::Vec3b>(0, 0)[0], 10 + i);  // RGB order: red first
  }
  EXPECT_FALSE(src.next());
  EXPECT_EQ(src.state(), SourceState::Finished);
  EXPECT_NE(src.describe().find(dir.string()), std::string::npos);
}

TEST_F(ReplayTest, PacesByRecordedTimeDividedByRate) {
  test::write_tiny_recording(dir, 4, 250);
  for (double rate : {1.0, 2.0, 0.5}) {
    clock = std::make_shared<test::FakePacingClock>();
    ReplaySource src(dir, ReplayOptions{rate, false, false}, clock);
    const auto start = clock->now();
    while (src.next()) {
    }
    // The first frame is due at once; the others at 250 ms / rate steps.
    ASSERT_EQ(clock->sleeps.size(), 3u) << rate;
    for (int k = 1; k <= 3; ++k) {
      const auto expected = start + std::chrono::nanoseconds(static_cast<long>(k * 250e6 / rate));
      EXPECT_EQ(clock->sleeps[k - 1].count(), expected.count()) << "rate " << rate << " frame " << k;
    }
  }
}

TEST_F(ReplayTest, DoesNotSleepWhenTheConsumerIsLate) {
  test::write_tiny_recording(dir, 3, 250);
  ReplaySource src(dir, ReplayOptions{}, clock);
  ASSERT_TRUE(src.next());
  clock->advance(2s);  // a slow consumer: frames 1 and 2 are overdue
  ASSERT_TRUE(src.next());
  ASSERT_TRUE(src.next());
  EXPECT_TRUE(clock->sleeps.empty());
}

TEST_F(ReplayTest, MaxRateNeverWaits) {
  test::write_tiny_recording(dir, 5);
  ReplaySource src(dir, ReplayOptions{1.0, true, false}, clock);
  int n = 0;
  while (src.next()) ++n;
  EXPECT_EQ(n, 5);
  EXPECT_TRUE(clock->sleeps.empty());
}

TEST_F(ReplayTest, LoopContinuesTimeAndIndex) {
  test::write_tiny_recording(dir, 3, 250);
  ReplaySource src(dir, ReplayOptions{1.0, true, true}, clock);
  std::vector<Frame> frames;
  for (int i = 0; i < 7; ++i) frames.push_back(*src.next());
  for (int i = 1; i < 7; ++i) {
    EXPECT_EQ(frames[i].index, frames[i - 1].index + 1);
    EXPECT_EQ(frames[i].t - frames[i - 1].t, std::chrono::nanoseconds(250ms)) << i;
  }
  EXPECT_EQ(src.passes_completed(), 2u);
  EXPECT_EQ(src.state(), SourceState::Replay);
}

TEST_F(ReplayTest, UnreadableFrameIsReportedAndSkipped) {
  test::write_tiny_recording(dir, 3);
  std::filesystem::remove(dir / "left" / "000001.png");
  std::vector<std::string> errors;
  ReplaySource src(dir, ReplayOptions{1.0, true, false}, clock,
                   [&](const std::string& e) { errors.push_back(e); });
  std::vector<std::int64_t> got;
  while (auto f = src.next()) got.push_back(f->index);
  EXPECT_EQ(got, (std::vector<std::int64_t>{0, 2}));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("000001.png"), std::string::npos) << errors[0];
  EXPECT_EQ(src.errors(), 1u);
}

TEST_F(ReplayTest, LoopOverUnreadableRecordingEnds) {
  test::write_tiny_recording(dir, 2);
  std::filesystem::remove(dir / "left" / "000000.png");
  std::filesystem::remove(dir / "left" / "000001.png");
  int errors = 0;
  ReplaySource src(dir, ReplayOptions{1.0, true, true}, clock, [&](const std::string&) { ++errors; });
  EXPECT_FALSE(src.next());
  EXPECT_EQ(src.state(), SourceState::Finished);
  EXPECT_EQ(errors, 3);  // two frames, then "no readable frame in a whole pass"
}

TEST_F(ReplayTest, CorruptIndexIsAnInputErrorNamingTheFile) {
  test::write_tiny_recording(dir, 2);
  std::ofstream(dir / "frames.jsonl", std::ios::app) << "{not json\n";
  try {
    ReplaySource src(dir, ReplayOptions{}, clock);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frames.jsonl"), std::string::npos) << e.what();
    EXPECT_EQ(e.line(), 3);
  }
}

TEST_F(ReplayTest, MissingRecordingAndBadRateAreErrors) {
  EXPECT_THROW(ReplaySource(tmp.path() / "nothing", ReplayOptions{}, clock), InputError);
  test::write_tiny_recording(dir, 2);
  EXPECT_THROW(ReplaySource(dir, ReplayOptions{0.0, false, false}, clock), std::invalid_argument);
  EXPECT_THROW(ReplaySource(dir, ReplayOptions{-1.0, false, false}, clock), std::invalid_argument);
}

TEST_F(ReplayTest, StopEndsAWaitingReplay) {
  test::write_tiny_recording(dir, 3);
  ReplaySource src(dir, ReplayOptions{}, clock);
  ASSERT_TRUE(src.next());
  src.stop();
  EXPECT_FALSE(src.next());
  EXPECT_EQ(src.state(), SourceState::Finished);
}

TEST_F(ReplayTest, ReplaysTheCourtyardDemo) {
  PROBELESS_REQUIRE_DEMO(demo);
  ReplaySource src(demo, ReplayOptions{1.0, true, false}, clock);
  int n = 0;
  while (auto f = src.next()) {
    EXPECT_EQ(f->left.cols, 640);
    ++n;
  }
  EXPECT_EQ(n, 14);
}

}  // namespace
}  // namespace probeless
