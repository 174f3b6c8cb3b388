#include "v4l2/v4l2_source.hpp"

#include "drivers/v4l2/fake_v4l2.hpp"
#include "probeless/error.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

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
  s.device = "/dev/video7";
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
  cv::Mat both(kH, 2 * kW, CV_8UC3, cv::Scalar(40, 120, 220));  // BGR, as imencode takes it
  both(cv::Rect(kW, 0, kW, kH)).setTo(cv::Scalar(200, 60, 10));
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", both, jpeg, {cv::IMWRITE_JPEG_QUALITY, 100});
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
  EXPECT_EQ(s.device, "/dev/video2");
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

}  // namespace
}  // namespace probeless::drivers
