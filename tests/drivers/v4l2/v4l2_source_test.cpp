#include "v4l2/v4l2_source.hpp"

#include "drivers/v4l2/fake_v4l2.hpp"
#include "probeless/error.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include "probeless/image_file.hpp"

#include <thread>

namespace probeless::drivers {
namespace {

constexpr int kW = 8, kH = 6;  // one view; the device sends 16x6

Rig small_rig() {
  Rig rig;
  rig.camera.model = "uvc";
  rig.camera.width = kW;
  rig.camera.height = kH;
  rig.camera.fx = rig.camera.fy = 10;
  rig.camera.cx = 3.5;
  rig.camera.cy = 2.5;
  rig.camera.baseline_m = 0.06;
  return rig;
}

V4l2Settings settings(const std::string& format) {
  V4l2Settings s;
  s.devices = {"/dev/video7"};
  s.pixel_format = format;
  s.reconnect = ReconnectPolicy{std::chrono::milliseconds(5), std::chrono::milliseconds(20),
                                std::chrono::milliseconds(200)};
  return s;
}

// A YUYV frame, grey (U = V = 128), luma y_left in the left view and y_right in the right.
std::vector<std::uint8_t> yuyv(std::uint8_t y_left, std::uint8_t y_right) {
  std::vector<std::uint8_t> b;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < 2 * kW; x += 2) {
      const std::uint8_t luma = x < kW ? y_left : y_right;
      b.insert(b.end(), {luma, 128, luma, 128});
    }
  return b;
}

// BT.601 video range, as UVC cameras send it.
double rgb_of_luma(int y) { return 1.164 * (y - 16); }

TEST(V4l2Source, YuyvFramesAreDecodedSplitAndStamped) {
  auto dev = std::make_shared<test::FakeV4l2>("/dev/video7", std::vector<std::uint32_t>{V4L2_PIX_FMT_YUYV},
                                              2 * kW, kH);
  for (std::uint32_t seq : {0u, 1u, 4u}) dev->push_frame(yuyv(100, 200), seq);  // the driver lost 2 and 3
  V4l2Source source(settings("YUYV"), small_rig(), {}, dev);
  std::optional<TimePoint> last;
  for (std::uint32_t seq : {0u, 1u, 4u}) {
    const std::optional<Frame> f = source.next();
    ASSERT_TRUE(f);
    ASSERT_EQ(f->left.size(), cv::Size(kW, kH));
    EXPECT_NEAR(f->left.at<cv::Vec3b>(2, 3)[1], rgb_of_luma(100), 1.5);
    EXPECT_NEAR(f->right.at<cv::Vec3b>(2, 3)[0], rgb_of_luma(200), 1.5);
    EXPECT_EQ(*f->device_frame_id, seq);
    if (last) {
      EXPECT_GT(f->t, *last);
    }
    last = f->t;
    const double off = seconds_between(*f->host_time, f->t);
    EXPECT_LT(std::abs(off), 1.0);  // UTC, near the host's receive time
  }
  EXPECT_EQ(source.stats().drops, 2u);
  EXPECT_EQ(source.state(), SourceState::Streaming);
}

TEST(V4l2Source, MjpegFramesAreDecoded) {
  cv::Mat both(kH, 2 * kW, CV_8UC3, cv::Scalar(40, 120, 220));  // BGR, as encode_jpeg takes it
  both(cv::Rect(kW, 0, kW, kH)).setTo(cv::Scalar(200, 60, 10));
  const std::vector<std::uint8_t> jpeg = encode_jpeg(both, 100, "test frame");
  auto dev = std::make_shared<test::FakeV4l2>(
      "/dev/video7", std::vector<std::uint32_t>{V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG}, 2 * kW, kH);
  dev->push_frame(jpeg, 0);
  V4l2Source source(settings("MJPEG"), small_rig(), {}, dev);
  const std::optional<Frame> f = source.next();
  ASSERT_TRUE(f);
  const cv::Vec3b l = f->left.at<cv::Vec3b>(3, 3), r = f->right.at<cv::Vec3b>(3, 3);
  EXPECT_NEAR(l[0], 220, 6);  // red first
  EXPECT_NEAR(l[2], 40, 6);
  EXPECT_NEAR(r[0], 10, 6);
  EXPECT_NEAR(r[2], 200, 6);
}

TEST(V4l2Source, AFormatTheDriverDoesNotOfferIsAClearError) {
  auto dev = std::make_shared<test::FakeV4l2>("/dev/video7", std::vector<std::uint32_t>{V4L2_PIX_FMT_YUYV},
                                              2 * kW, kH);
  V4l2Source source(settings("MJPEG"), small_rig(), {}, dev);
  try {
    source.next();
    FAIL() << "no error";
  } catch (const DeviceLost& e) {
    FAIL() << "not a lost device: " << e.what();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("asked for MJPEG 16x6, the driver offers YUYV 16x6 (formats: YUYV)"),
              std::string::npos)
        << e.what();
  }
}

TEST(V4l2Source, AnUnpluggedCameraIsReopenedWhenItReturns) {
  auto dev = std::make_shared<test::FakeV4l2>("/dev/video7", std::vector<std::uint32_t>{V4L2_PIX_FMT_YUYV},
                                              2 * kW, kH);
  dev->push_frame(yuyv(50, 60), 0);
  V4l2Source source(settings("YUYV"), small_rig(), {}, dev);
  ASSERT_TRUE(source.next());
  dev->unplug();
  std::thread plug([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    dev->replug();
    dev->push_frame(yuyv(70, 80), 0);  // a reopened device counts from 0 again
  });
  const std::optional<Frame> f = source.next();
  plug.join();
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->after_gap);
  EXPECT_EQ(source.stats().reconnects, 1u);
  EXPECT_EQ(source.stats().drops, 0u);
  EXPECT_GE(dev->opens(), 2);
}

TEST(V4l2Source, AbsentDeviceIsRetriedUntilStopped) {
  auto dev = std::make_shared<test::FakeV4l2>("/dev/video3", std::vector<std::uint32_t>{V4L2_PIX_FMT_YUYV},
                                              2 * kW, kH);
  V4l2Source source(settings("YUYV"), small_rig(), {}, dev);  // asks for /dev/video7
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    source.stop();
  });
  EXPECT_FALSE(source.next());
  stopper.join();
  EXPECT_EQ(source.state(), SourceState::Reconnecting);
}

TEST(V4l2Settings, KeysAndErrors) {
  const V4l2Settings s =
      parse_v4l2_settings(toml::parse("rig = \"/r.json\"\ndevice = \"/dev/video2\"\npixel_format = "
                                      "\"MJPEG\"\nwidth = 1280\nheight = 480\n"),
                          "p.toml");
  EXPECT_EQ(s.devices, std::vector<std::string>{"/dev/video2"});
  EXPECT_EQ(s.pixel_format, "MJPEG");
  EXPECT_EQ(s.width, 1280);
  try {
    parse_v4l2_settings(toml::parse("rig = \"r\"\npixel_format = \"H264\"\n"), "p.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(
        std::string(e.what()).find("p.toml:2: [source.v4l2] pixel_format: expected \"YUYV\" or \"MJPEG\""),
        std::string::npos)
        << e.what();
  }
}

// One view (kW x kH), grey with luma y.
std::vector<std::uint8_t> yuyv_view(std::uint8_t y) {
  std::vector<std::uint8_t> b;
  for (int i = 0; i < kW * kH / 2; ++i) b.insert(b.end(), {y, 128, y, 128});
  return b;
}

std::int64_t monotonic_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

TEST(V4l2Source, TwoDevicesArePairedByBufferTimeAndUnpairedFramesCounted) {
  const std::vector<std::uint32_t> yuyv_only{V4L2_PIX_FMT_YUYV};
  auto left = std::make_shared<test::FakeV4l2>("/dev/video0", yuyv_only, kW, kH);
  auto right = std::make_shared<test::FakeV4l2>("/dev/video2", yuyv_only, kW, kH);
  // 25 Hz from 1 s ago; the right camera is 0.3 ms late and never delivered
  // its frame 4 (the driver's sequence jumps 3 -> 5). Each frame's luma
  // names it: 20 + 10 i.
  const std::int64_t t0 = (monotonic_now_ns() - 1'000'000'000) / 1000 * 1000;  // buffer times are in us
  for (std::uint32_t i = 0; i < 8; ++i) {
    const std::int64_t t = t0 + i * 40'000'000;
    const auto luma = static_cast<std::uint8_t>(20 + 10 * i);
    left->push_frame(yuyv_view(luma), i, t);
    if (i != 4) right->push_frame(yuyv_view(luma), i, t + 300'000);
  }
  V4l2Settings s = settings("YUYV");
  s.devices = {"/dev/video0", "/dev/video2"};
  s.pair_tolerance_ns = 5'000'000;
  V4l2Source source(s, small_rig(), {}, std::make_shared<test::FakeV4l2Pair>(left, right));
  EXPECT_EQ(source.describe(), "v4l2 /dev/video0 + /dev/video2");
  std::vector<std::uint64_t> ids;
  std::optional<TimePoint> last;
  for (int n = 0; n < 7; ++n) {
    const std::optional<Frame> f = source.next();
    ASSERT_TRUE(f) << n;
    ASSERT_EQ(f->left.size(), cv::Size(kW, kH));
    ASSERT_EQ(f->right.size(), cv::Size(kW, kH));
    const std::uint64_t id = *f->device_frame_id;
    ids.push_back(id);
    // Left and right of one pair are the same trigger's frames.
    EXPECT_NEAR(f->left.at<cv::Vec3b>(1, 1)[1], rgb_of_luma(20 + 10 * static_cast<int>(id)), 1.5) << id;
    EXPECT_NEAR(f->right.at<cv::Vec3b>(1, 1)[1], rgb_of_luma(20 + 10 * static_cast<int>(id)), 1.5) << id;
    EXPECT_EQ(*f->device_timestamp_ns, t0 + static_cast<std::int64_t>(id) * 40'000'000);
    if (last) {
      EXPECT_GT(f->t, *last);
    }
    last = f->t;
  }
  EXPECT_EQ(ids, (std::vector<std::uint64_t>{0, 1, 2, 3, 5, 6, 7}));
  // The right driver's sequence gap, and the left frame 4 that found no mate.
  EXPECT_EQ(source.stats().drops, 2u);
  EXPECT_EQ(source.stats().frames, 7u);
}

TEST(V4l2Source, APairWhoseRightDeviceIsUnpluggedIsReopened) {
  const std::vector<std::uint32_t> yuyv_only{V4L2_PIX_FMT_YUYV};
  auto left = std::make_shared<test::FakeV4l2>("/dev/video0", yuyv_only, kW, kH);
  auto right = std::make_shared<test::FakeV4l2>("/dev/video2", yuyv_only, kW, kH);
  const std::int64_t t0 = monotonic_now_ns();
  left->push_frame(yuyv_view(50), 0, t0);
  right->push_frame(yuyv_view(50), 0, t0);
  V4l2Settings s = settings("YUYV");
  s.devices = {"/dev/video0", "/dev/video2"};
  V4l2Source source(s, small_rig(), {}, std::make_shared<test::FakeV4l2Pair>(left, right));
  ASSERT_TRUE(source.next());
  right->unplug();
  std::thread replug([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(60));
    right->replug();
    left->push_frame(yuyv_view(60), 0, t0 + 40'000'000);  // both drivers restart their sequence
    right->push_frame(yuyv_view(60), 0, t0 + 40'000'000);
  });
  const std::optional<Frame> f = source.next();
  replug.join();
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->after_gap);
  EXPECT_EQ(source.stats().reconnects, 1u);
  EXPECT_GE(right->opens(), 2);
}

TEST(V4l2Settings, TwoDevicesAndTheirErrors) {
  const V4l2Settings s = parse_v4l2_settings(
      toml::parse(
          "rig = \"/r.json\"\ndevices = [\"/dev/video0\", \"/dev/video2\"]\npair_tolerance_us = 2000\n"),
      "p.toml");
  EXPECT_EQ(s.devices, (std::vector<std::string>{"/dev/video0", "/dev/video2"}));
  EXPECT_EQ(s.pair_tolerance_ns, 2'000'000);
  auto error_of = [](const std::string& text) -> std::string {
    try {
      parse_v4l2_settings(toml::parse(text), "p.toml");
    } catch (const InputError& e) {
      return e.what();
    }
    return "(parsed)";
  };
  EXPECT_NE(error_of("rig = \"r\"\ndevice = \"/dev/video0\"\ndevices = [\"/dev/video1\"]\n").find("not both"),
            std::string::npos);
  EXPECT_NE(error_of("rig = \"r\"\ndevices = [\"/dev/video0\", \"/dev/video0\"]\n").find("two different"),
            std::string::npos);
  EXPECT_NE(error_of("rig = \"r\"\ndevices = [\"a\", \"b\", \"c\"]\n").find("two different"),
            std::string::npos);
  EXPECT_NE(error_of("rig = \"r\"\npair_tolerance_us = 100\n").find("only for two devices"),
            std::string::npos);
}

}  // namespace
}  // namespace probeless::drivers
