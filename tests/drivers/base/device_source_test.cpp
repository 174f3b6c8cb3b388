#include "drivers/base/scripted_device.hpp"
#include "drivers/encoder/scripted_edges.hpp"
#include "encoder/encoder_angles.hpp"
#include "probeless/pose.hpp"

#include <gtest/gtest.h>

#include <ctime>

namespace probeless {
namespace {

using std::chrono::milliseconds;
using test::Connection;
using test::ScriptedDevice;

ReconnectPolicy quick_policy() {
  return ReconnectPolicy{milliseconds(2), milliseconds(16), milliseconds(30)};
}

TEST(DeviceSource, NumbersFramesAndStampsTheHostTime) {
  ScriptedDevice source({{0, 3, false}, {0, 1, false}}, quick_policy());
  EXPECT_EQ(source.state(), SourceState::Reconnecting);  // nothing opened yet
  for (int i = 0; i < 3; ++i) {
    const auto f = source.next();
    ASSERT_TRUE(f);
    EXPECT_EQ(f->index, i);
    EXPECT_TRUE(f->host_time);
    EXPECT_FALSE(f->after_gap);
    EXPECT_EQ(source.state(), SourceState::Streaming);
  }
  EXPECT_EQ(source.stats().frames, 3u);
  EXPECT_EQ(source.stats().reconnects, 0u);
}

TEST(DeviceSource, ALostDeviceIsReopenedAndTheFirstFrameAfterItFlagsTheGap) {
  ScriptedDevice source({{0, 2, false}, {3, 2, false}}, quick_policy());
  std::vector<Frame> frames;
  for (int i = 0; i < 4; ++i) frames.push_back(*source.next());
  EXPECT_FALSE(frames[1].after_gap);
  EXPECT_TRUE(frames[2].after_gap);
  EXPECT_FALSE(frames[3].after_gap);
  EXPECT_EQ(frames[3].index, 3);  // numbering continues across the gap
  EXPECT_EQ(source.stats().reconnects, 1u);
  EXPECT_EQ(source.closes, 1);
  // One open, then three failed reopen attempts and the successful one.
  ASSERT_EQ(source.state_at_open.size(), 5u);
  EXPECT_EQ(source.state_at_open[1], SourceState::Reconnecting);
  ASSERT_FALSE(source.messages.empty());
  EXPECT_NE(source.messages[0].find("device lost (cable pulled)"), std::string::npos);
  EXPECT_NE(source.messages.back().find("reconnected"), std::string::npos);
}

TEST(DeviceSource, ReopenAttemptsBackOffExponentiallyUpToTheLimit) {
  ScriptedDevice source({{7, 1, false}}, quick_policy());
  ASSERT_TRUE(source.next());
  ASSERT_EQ(source.open_attempts.size(), 8u);
  // The waits after failures 1..7 are at least 2, 4, 8, 16, 16, 16, 16 ms.
  const int expected_ms[] = {2, 4, 8, 16, 16, 16, 16};
  for (int i = 0; i < 7; ++i)
    EXPECT_GE(source.open_attempts[i + 1] - source.open_attempts[i], milliseconds(expected_ms[i]))
        << "attempt " << i + 1;
  // A repeated failure is logged once.
  EXPECT_EQ(source.messages.size(), 1u);
}

TEST(DeviceSource, ADeviceThatStopsSendingCountsAsLost) {
  ScriptedDevice source({{0, 1, true}, {0, 1, false}}, quick_policy());
  ASSERT_TRUE(source.next());
  const auto f = source.next();  // waits out frame_timeout, then reopens
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->after_gap);
  EXPECT_EQ(source.stats().reconnects, 1u);
  EXPECT_NE(source.messages[0].find("no frame for 30 ms"), std::string::npos);
}

TEST(DeviceSource, ADeviceSendingOnlyIncompleteFramesIsNotLost) {
  ScriptedDevice source({{0, 1, true, true}}, quick_policy());
  ASSERT_TRUE(source.next());
  std::thread stopper([&] {
    std::this_thread::sleep_for(milliseconds(150));  // five frame timeouts
    source.stop();
  });
  EXPECT_FALSE(source.next());
  stopper.join();
  EXPECT_EQ(source.closes, 0);
  EXPECT_EQ(source.state(), SourceState::Streaming);
}

TEST(DeviceSource, AConfigurationErrorEndsTheSource) {
  ScriptedDevice source({{0, 1, false}}, quick_policy());
  source.throw_config_error = true;
  EXPECT_THROW(source.next(), std::invalid_argument);
}

TEST(DeviceSource, StopMakesNextReturnAtOnce) {
  ScriptedDevice source({{1000000, 0, false}}, quick_policy());
  std::thread stopper([&] {
    std::this_thread::sleep_for(milliseconds(20));
    source.stop();
  });
  EXPECT_FALSE(source.next());
  stopper.join();
}

// A camera whose frames are stamped at the times the test gives (device
// time already mapped to UTC, as a back end delivers them).
class StampedCamera : public DeviceSource {
 public:
  StampedCamera() : DeviceSource(Rig{}, quick_policy(), nullptr) {}
  ~StampedCamera() override { close_if_open(); }
  std::string describe() const override { return "stamped"; }
  std::deque<TimePoint> stamps;

 protected:
  void open_device() override {}
  std::optional<Frame> read_device(std::chrono::milliseconds) override {
    if (stamps.empty()) throw DeviceLost("no more stamps");
    Frame f;
    f.t = stamps.front();
    stamps.pop_front();
    return f;
  }
  void close_device() noexcept override {}
};

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// UTC of a CLOCK_MONOTONIC time, as the encoder reader stamps its edges.
TimePoint utc_of(std::int64_t monotonic) {
  const auto utc = std::chrono::time_point_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now());
  return utc - std::chrono::nanoseconds(monotonic_ns() - monotonic);
}

double optical_axis_angle_deg(const Frame& a, const Frame& b) {
  const Pose base{level_north_looking(), {}};
  return rotation_angle_between_deg(pose_at(base, a.pan_deg, a.tilt_deg).R_world_from_camera,
                                    pose_at(base, b.pan_deg, b.tilt_deg).R_world_from_camera);
}

TEST(DeviceSource, FramesCarryTheEncoderAnglesAtTheirTimeAndAMoveChangesThePose) {
  auto reader = std::make_unique<drivers::test::ScriptedEdges>(std::map<unsigned, bool>{});
  drivers::test::ScriptedEdges& edges = *reader;
  drivers::EncoderAxis pan{0, 1, std::nullopt, {}};
  pan.decoder.counts_per_rev = 400;  // 0.9 degrees a count
  auto angles = std::make_shared<drivers::EncoderAngles>(std::move(reader), pan, std::nullopt);
  edges.drain();  // the reader has read once: the pan is 0 from here on
  // The move starts 20 ms from now (the reader sees edges as they happen).
  const std::int64_t start = monotonic_ns() + 20'000'000;
  edges.push(drivers::test::forward(0, 1, 40, start, 1'000'000));  // 36 degrees in 40 ms
  edges.drain();
  std::this_thread::sleep_for(milliseconds(80));  // the move is over
  StampedCamera camera;
  camera.attach_angles(angles);
  camera.stamps = {utc_of(start - 1'000'000), utc_of(start + 19'500'000), utc_of(monotonic_ns())};
  const Frame before = *camera.next(), during = *camera.next(), after = *camera.next();
  ASSERT_TRUE(before.pan_deg && during.pan_deg && after.pan_deg);
  EXPECT_FALSE(after.tilt_deg);  // no tilt encoder
  EXPECT_NEAR(*before.pan_deg, 0.0, 1e-9);
  EXPECT_NEAR(*during.pan_deg, 18.0, 1e-9);  // 20 counts: the 21st comes at 20 ms
  EXPECT_NEAR(*after.pan_deg, 36.0, 1e-9);
  EXPECT_NEAR(optical_axis_angle_deg(before, after), 36.0, 1e-6);
  EXPECT_NEAR(optical_axis_angle_deg(before, before), 0.0, 1e-9);
}

TEST(DeviceSource, AnEncoderThatLostItsPositionGivesNoAngleUntilTheIndexPulse) {
  auto reader = std::make_unique<drivers::test::ScriptedEdges>(std::map<unsigned, bool>{});
  drivers::test::ScriptedEdges& edges = *reader;
  drivers::EncoderAxis tilt{3, 4, 5u, {}};
  tilt.decoder.counts_per_rev = 400;
  tilt.decoder.index_count = 100;  // 90 degrees at the index
  auto angles = std::make_shared<drivers::EncoderAngles>(std::move(reader), std::nullopt, tilt);
  StampedCamera camera;
  camera.attach_angles(angles);
  edges.drain();
  camera.stamps = {utc_of(monotonic_ns())};
  EXPECT_NEAR(*camera.next()->tilt_deg, 0.0, 1e-9);

  const std::int64_t t = monotonic_ns();
  edges.push({{3, true, t}, {3, true, t + 1000}});  // A rose twice: an edge pair was lost
  edges.drain();
  camera.stamps = {utc_of(monotonic_ns())};
  const Frame lost = *camera.next();
  EXPECT_FALSE(lost.tilt_deg);
  EXPECT_FALSE(lost.pan_deg);

  const std::int64_t u = monotonic_ns();
  edges.push({{5, true, u}, {5, false, u + 1000}});  // the index pulse re-zeroes the count
  edges.drain();
  camera.stamps = {utc_of(monotonic_ns())};
  const Frame found = *camera.next();
  ASSERT_TRUE(found.tilt_deg);
  EXPECT_NEAR(*found.tilt_deg, 90.0, 1e-9);
}

TEST(DeviceSource, AFrameLongAfterTheLastReadingHasNoAngles) {
  auto reader = std::make_unique<drivers::test::ScriptedEdges>(std::map<unsigned, bool>{});
  drivers::test::ScriptedEdges& edges = *reader;
  auto angles = std::make_shared<drivers::EncoderAngles>(
      std::move(reader), drivers::EncoderAxis{0, 1, {}, {}}, std::nullopt, milliseconds(250));
  edges.drain();
  StampedCamera camera;
  camera.attach_angles(angles);
  camera.stamps = {utc_of(monotonic_ns()) + std::chrono::seconds(2)};
  EXPECT_FALSE(camera.next()->pan_deg);
}

}  // namespace
}  // namespace probeless
