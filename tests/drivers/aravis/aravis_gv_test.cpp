// End to end over the GigE Vision protocol on loopback, against Aravis' fake
// GigE Vision camera (512x512 Mono8 at 25 Hz, viewed as two 256x512 halves).
#include "aravis/aravis_source.hpp"

#include "drivers/aravis/fake_gv_camera.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>

namespace probeless::drivers {
namespace {

using Clock = std::chrono::steady_clock;

Rig half_rig() {
  Rig rig;
  rig.camera.model = "fake-gv";
  rig.camera.width = 256;
  rig.camera.height = 512;
  rig.camera.fx = rig.camera.fy = 300;
  rig.camera.cx = 127.5;
  rig.camera.cy = 255.5;
  rig.camera.baseline_m = 0.1;
  return rig;
}

AravisSettings gv_settings() {
  AravisSettings s;
  AravisDeviceConfig d;
  d.id = test::kFakeGvAddress;
  d.pixel_format = "Mono8";
  d.width = 512;
  d.height = 512;
  d.buffers = 16;
  s.devices = {d};
  return s;
}

#define SKIP_WITHOUT_FAKE_GV_CAMERA()                                                            \
  if (!test::FakeGvCamera::available())                                                          \
  GTEST_SKIP() << test::kFakeGvCamera << " is not installed (Debian package aravis-tools): the " \
               << "GigE Vision tests need it"

// The frames between the first and the last of `frames` that never arrived,
// by the camera's frame counter. GigE Vision block ids count 1..65535 and
// then start over at 1; the fake camera starts near the end, so a capture of
// a few hundred frames crosses the wrap.
std::int64_t missing_by_frame_id(const std::vector<Frame>& frames) {
  std::int64_t missing = 0;
  for (std::size_t i = 1; i < frames.size(); ++i) {
    const auto a = static_cast<std::int64_t>(*frames[i - 1].device_frame_id);
    const auto b = static_cast<std::int64_t>(*frames[i].device_frame_id);
    missing += b > a ? b - a - 1 : (65535 - a) + (b - 1);
  }
  return missing;
}

struct Capture {
  std::vector<Frame> frames;
  std::uint64_t drops_between = 0;  // drops counted from the first frame to the last
};

Capture capture(AravisSource& source, int n) {
  Capture c;
  std::uint64_t drops_at_first = 0;
  while (static_cast<int>(c.frames.size()) < n) {
    std::optional<Frame> f = source.next();
    if (!f) continue;
    if (c.frames.empty()) drops_at_first = source.stats().drops;
    c.frames.push_back(std::move(*f));
  }
  c.drops_between = source.stats().drops - drops_at_first;
  return c;
}

TEST(AravisGigE, NoFrameIsLostWithoutPacketLoss) {
  SKIP_WITHOUT_FAKE_GV_CAMERA();
  test::FakeGvCamera camera;
  AravisSource source(gv_settings(), half_rig(), {});
  const Capture c = capture(source, 75);
  EXPECT_EQ(missing_by_frame_id(c.frames), 0);
  EXPECT_EQ(c.drops_between, 0u);
  EXPECT_EQ(source.stats().errors, 0u);
  EXPECT_EQ(c.frames.back().left.size(), cv::Size(256, 512));
  RecordProperty("frames", 75);
}

TEST(AravisGigE, EveryFrameLostToPacketLossIsCounted) {
  SKIP_WITHOUT_FAKE_GV_CAMERA();
  test::FakeGvCamera camera(10);  // 1 % of the stream packets never leave the camera
  AravisSource source(gv_settings(), half_rig(), {});
  const Capture c = capture(source, 60);
  const std::int64_t missing = missing_by_frame_id(c.frames);
  EXPECT_EQ(static_cast<std::int64_t>(c.drops_between), missing);
  std::cout << "1 % packet loss: " << c.frames.size() << " frames delivered (ids "
            << *c.frames.front().device_frame_id << " to " << *c.frames.back().device_frame_id << "), "
            << missing << " missing, " << c.drops_between << " counted as drops\n";
  RecordProperty("missing", static_cast<int>(missing));
}

TEST(AravisGigE, ReconnectsAfterTheCameraIsKilledAndRestarted) {
  SKIP_WITHOUT_FAKE_GV_CAMERA();
  test::FakeGvCamera camera;
  AravisSettings s = gv_settings();
  s.reconnect.frame_timeout = std::chrono::milliseconds(500);
  AravisSource source(s, half_rig(), {});
  capture(source, 10);
  camera.kill();
  // Keep reading (as the capture thread does) until the loss is noticed.
  std::atomic<bool> done{false};
  std::optional<Frame> after;
  Clock::time_point restarted;
  std::thread reader([&] {
    while (!done) {
      std::optional<Frame> f = source.next();
      if (f && f->after_gap) {
        after = std::move(f);
        done = true;
      }
    }
  });
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (source.state() == SourceState::Streaming && Clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_NE(source.state(), SourceState::Streaming);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the camera stays away a while
  camera.start();
  restarted = Clock::now();
  while (!done && Clock::now() - restarted < std::chrono::seconds(10))
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  const double seconds = std::chrono::duration<double>(Clock::now() - restarted).count();
  source.stop();
  done = true;
  reader.join();
  ASSERT_TRUE(after) << "no frame within 10 s of the restart";
  EXPECT_EQ(source.stats().reconnects, 1u);
  EXPECT_EQ(source.state(), SourceState::Streaming);
  std::cout << "first frame " << seconds << " s after the camera restarted\n";
  RecordProperty("reconnect_ms", static_cast<int>(seconds * 1000));
}

}  // namespace
}  // namespace probeless::drivers
