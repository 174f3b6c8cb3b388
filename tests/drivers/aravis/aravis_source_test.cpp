#include "aravis/aravis_source.hpp"

#include "drivers/aravis/fake_camera.hpp"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <thread>

namespace probeless::drivers {
namespace {

constexpr int kW = 64, kH = 48;

Rig small_rig() {
  Rig rig;
  rig.camera.model = "fake";
  rig.camera.width = kW;
  rig.camera.height = kH;
  rig.camera.fx = rig.camera.fy = 50;
  rig.camera.cx = 31.5;
  rig.camera.cy = 23.5;
  rig.camera.baseline_m = 0.1;
  return rig;
}

// n side-by-side frames of random content: left | right, 2W x H RGB8.
std::vector<cv::Mat> side_by_side_frames(int n) {
  std::vector<cv::Mat> frames;
  cv::RNG rng(14);
  for (int i = 0; i < n; ++i) {
    cv::Mat both(kH, 2 * kW, CV_8UC3);
    rng.fill(both, cv::RNG::UNIFORM, 0, 256);
    frames.push_back(both);
  }
  return frames;
}

AravisSettings fake_settings(test::FakeCameraFeed& feed, int width, int height) {
  AravisSettings s;
  s.fake_interface = true;
  AravisDeviceConfig d;
  d.id = "Fake_1";
  d.pixel_format = "RGB8";
  d.width = width;
  d.height = height;
  d.exposure_us = 5000;
  d.on_open = feed.installer();
  s.devices = {d};
  return s;
}

TEST(AravisSource, ServesTheFakeCamerasFramesSideBySideExactly) {
  test::FakeCameraFeed feed(side_by_side_frames(5));
  AravisSource source(fake_settings(feed, 2 * kW, kH), small_rig(),
                      [](SourceLogLevel, const std::string& m) { ADD_FAILURE() << m; });
  std::optional<TimePoint> last_t;
  for (int i = 0; i < 12; ++i) {
    const std::optional<Frame> f = source.next();
    ASSERT_TRUE(f) << "frame " << i;
    ASSERT_EQ(f->left.size(), cv::Size(kW, kH));
    ASSERT_EQ(f->left.type(), CV_8UC3);
    // The frame is one of the served images, both halves of the same one.
    int matches = 0;
    for (const cv::Mat& both : feed.images())
      if (cv::norm(f->left, both(cv::Rect(0, 0, kW, kH)), cv::NORM_INF) == 0 &&
          cv::norm(f->right, both(cv::Rect(kW, 0, kW, kH)), cv::NORM_INF) == 0)
        ++matches;
    EXPECT_EQ(matches, 1) << "frame " << i;
    EXPECT_TRUE(f->device_timestamp_ns);
    EXPECT_TRUE(f->host_time);
    if (last_t) {
      EXPECT_GT(f->t, *last_t);
    }
    last_t = f->t;
    ASSERT_TRUE(f->exposure.exposure_us);
    EXPECT_DOUBLE_EQ(*f->exposure.exposure_us, 5000);
    EXPECT_FALSE(f->exposure.gain_db);  // not fixed by the config: the camera's reading may be stale
  }
  EXPECT_EQ(source.state(), SourceState::Streaming);
  EXPECT_EQ(source.stats().frames, 12u);
  EXPECT_EQ(source.stats().drops, 0u);
  EXPECT_EQ(source.stats().errors, 0u);
}

TEST(AravisSource, AnImageOfTheWrongSizeIsAConfigurationError) {
  test::FakeCameraFeed feed(side_by_side_frames(1));
  AravisSource source(fake_settings(feed, 100, kH), small_rig(), {});
  try {
    source.next();
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("the camera sends 100x48 images"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("need 128x48"), std::string::npos) << e.what();
  }
}

TEST(AravisSource, ARejectedSettingNamesTheFeature) {
  test::FakeCameraFeed feed(side_by_side_frames(1));
  AravisSettings s = fake_settings(feed, 2 * kW, kH);
  s.devices[0].pixel_format = "Mono7";
  AravisSource source(s, small_rig(), {});
  try {
    source.next();
    FAIL() << "no error";
  } catch (const DeviceLost& e) {
    FAIL() << "a rejected setting is not a lost device: " << e.what();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("camera Fake_1: PixelFormat = Mono7"), std::string::npos)
        << e.what();
  }
}

TEST(AravisSource, AnAbsentCameraIsRetriedUntilStopped) {
  test::FakeCameraFeed feed(side_by_side_frames(1));
  AravisSettings s = fake_settings(feed, 2 * kW, kH);
  s.devices[0].id = "Fake_absent";
  std::vector<std::string> messages;
  AravisSource source(s, small_rig(), [&](SourceLogLevel, const std::string& m) { messages.push_back(m); });
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    source.stop();
  });
  EXPECT_FALSE(source.next());
  stopper.join();
  EXPECT_EQ(source.state(), SourceState::Reconnecting);
  EXPECT_EQ(source.stats().frames, 0u);
  ASSERT_EQ(messages.size(), 1u);  // logged once, however often it was retried
  EXPECT_NE(messages[0].find("Fake_absent"), std::string::npos) << messages[0];
}

// Two fake cameras, stamped as if triggered together (frame id k at k x 40 ms),
// except that the right camera's every fifth frame comes 10 ms late (a missed
// trigger): those frames and their left mates are dropped, every other frame
// is paired with its own mate.
TEST(AravisSource, TwoCamerasArePairedByTimestampAndNeverMispaired) {
  std::vector<cv::Mat> left, right;
  for (int k = 0; k < 50; ++k) {
    left.emplace_back(kH, kW, CV_8UC3, cv::Scalar(k, 0, 0));
    right.emplace_back(kH, kW, CV_8UC3, cv::Scalar(k, 1, 0));
  }
  test::FakeCameraFeed left_feed(left), right_feed(right);
  left_feed.timestamp = [](std::uint64_t id) { return static_cast<std::int64_t>(id) * 40'000'000; };
  right_feed.timestamp = [](std::uint64_t id) {
    return static_cast<std::int64_t>(id) * 40'000'000 + (id % 5 == 0 ? 10'000'000 : 200'000);
  };
  AravisSettings s = fake_settings(left_feed, kW, kH);
  s.layout = StereoLayout::Pair;
  s.devices.push_back(s.devices[0]);
  s.devices[1].on_open = right_feed.installer();
  AravisSource source(s, small_rig(), {});
  for (int i = 0; i < 16; ++i) {
    const std::optional<Frame> f = source.next();
    ASSERT_TRUE(f);
    const int k = f->left.at<cv::Vec3b>(0, 0)[0];
    EXPECT_EQ(f->right.at<cv::Vec3b>(0, 0)[0], k) << "mispaired";
    EXPECT_EQ(f->right.at<cv::Vec3b>(0, 0)[1], 1);
    EXPECT_NE(k % 5, 0) << "a late frame was paired";
  }
  // Four good pairs come between two late frames, each late one costing two drops.
  EXPECT_GE(source.stats().drops, 2u * (16 / 4 - 1));
}

}  // namespace
}  // namespace probeless::drivers
