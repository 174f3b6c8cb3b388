#include "probeless/recording.hpp"
#include "recording/recording_fixture.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <iostream>
#include <random>
#include <thread>

using namespace probeless;
using namespace probeless::test;

namespace {

Rig small_rig(bool with_disparity) {
  Rig rig;
  rig.camera = {"writer-test", 16, 12, true, 20, 21, 7.5, 5.5, 0.12, {CameraResponse::Kind::Gamma, 2.2}};
  if (with_disparity) rig.disparity = DisparityEncoding{256.0, 0};
  rig.pose.R_world_from_camera = cv::Matx33d(1, 0, 0, 0, 0, 1, 0, -1, 0);
  rig.pose.camera_position_m = {1, 2, 3};
  rig.site = {48.2082, 16.3738, 190};
  return rig;
}

}  // namespace

TEST(RecordingWriter, RoundTripIsIdentical) {
  TempDir tmp;
  const Rig rig = small_rig(true);
  std::mt19937 rng(7);
  std::vector<Frame> written;
  {
    RecordingWriter w(tmp.path(), rig);
    for (int i = 0; i < 3; ++i) {
      Frame f;
      f.index = 10 + i;
      f.t = *parse_iso8601_utc("2024-04-18T08:00:00.000Z") + std::chrono::nanoseconds(250'000'123LL * i);
      f.left = cv::Mat(12, 16, i == 2 ? CV_16UC3 : CV_8UC3);
      f.right = cv::Mat(12, 16, f.left.type());
      cv::randu(f.left, 0, i == 2 ? 65535 : 255);
      cv::randu(f.right, 0, i == 2 ? 65535 : 255);
      f.disparity = cv::Mat(12, 16, CV_32FC1);
      for (int y = 0; y < 12; ++y)
        for (int x = 0; x < 16; ++x)
          f.disparity.at<float>(y, x) = static_cast<float>((rng() % 20000) / 256.0);
      f.disparity.at<float>(0, 0) = NAN;
      if (i == 1) {
        f.pan_deg = 12.5;
        f.tilt_deg = -3.0;
      }
      w.write(f);
      written.push_back(f);
    }
    EXPECT_EQ(w.frames_written(), 3u);
  }
  RecordingReader r(tmp.path());
  EXPECT_EQ(r.rig().camera.model, rig.camera.model);
  EXPECT_EQ(r.rig().camera.response.kind, CameraResponse::Kind::Gamma);
  EXPECT_DOUBLE_EQ(r.rig().camera.response.gamma, 2.2);
  EXPECT_DOUBLE_EQ(r.rig().camera.fy, 21);
  EXPECT_EQ(r.rig().pose.R_world_from_camera, rig.pose.R_world_from_camera);
  EXPECT_EQ(r.rig().pose.camera_position_m, rig.pose.camera_position_m);
  EXPECT_DOUBLE_EQ(r.rig().site.latitude_deg, rig.site.latitude_deg);
  ASSERT_EQ(r.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const Frame f = r.load(i);
    const Frame& w = written[i];
    EXPECT_EQ(f.index, w.index);
    EXPECT_EQ(f.t, w.t);
    EXPECT_EQ(f.left.type(), w.left.type());
    EXPECT_EQ(cv::norm(f.left, w.left, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(f.right, w.right, cv::NORM_INF), 0);
    EXPECT_TRUE(std::isnan(f.disparity.at<float>(0, 0)));
    for (int y = 0; y < 12; ++y)
      for (int x = (y == 0 ? 1 : 0); x < 16; ++x) {
        const float a = f.disparity.at<float>(y, x), b = w.disparity.at<float>(y, x);
        if (b * 256.0f < 0.5f)
          EXPECT_TRUE(std::isnan(a));  // encodes to the invalid value
        else
          EXPECT_FLOAT_EQ(a, b);
      }
    EXPECT_EQ(f.pan_deg, w.pan_deg);
  }
}

TEST(RecordingWriter, RejectsNonIncreasingTime) {
  TempDir tmp;
  RecordingWriter w(tmp.path(), small_rig(false));
  Frame f;
  f.t = *parse_iso8601_utc("2024-04-18T08:00:00.000Z");
  f.left = cv::Mat(12, 16, CV_8UC3, cv::Scalar::all(9));
  f.right = f.left.clone();
  w.write(f);
  EXPECT_THROW(w.write(f), InputError);
  RecordingReader r(tmp.path());
  EXPECT_EQ(r.size(), 1u);  // what was written stays a valid recording
}

namespace {

// Frame k of the crash test: its content follows from k alone.
Frame numbered_frame(std::int64_t k) {
  Frame f;
  f.index = k;
  f.t = *parse_iso8601_utc("2026-06-21T12:00:00Z") + std::chrono::milliseconds(40 * k);
  f.left = cv::Mat(12, 16, CV_8UC3);
  f.right = cv::Mat(12, 16, CV_8UC3);
  cv::RNG rng(static_cast<std::uint64_t>(k) + 1);
  rng.fill(f.left, cv::RNG::UNIFORM, 0, 256);
  rng.fill(f.right, cv::RNG::UNIFORM, 0, 256);
  f.exposure.exposure_us = 1000.0 + static_cast<double>(k);
  return f;
}

// A child process that records numbered frames until it is killed, its
// images written on `threads` threads.
[[noreturn]] void record_forever(const std::filesystem::path& dir, int threads) {
  try {
    RecordingWriter w(dir, small_rig(false), RecordingWriteOptions{true, 1, threads});
    for (std::int64_t k = 0;; ++k) w.write(numbered_frame(k));
  } catch (...) {
    _exit(3);
  }
}

}  // namespace

TEST(RecordingWriter, SyncedRecordingSurvivesKillNineAnywhere) {
  std::mt19937 rng(14);
  std::uniform_int_distribution<int> delay_us(0, 250000);
  std::size_t total_listed = 0;
  for (int run = 0; run < 50; ++run) {
    TempDir tmp;
    const auto dir = tmp.path() / "rec";
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) record_forever(dir, run % 2 == 0 ? 1 : 3);  // half the runs batch their lines
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "run " << run << ": the recorder stopped by itself";
    // Killed before recording.json was in place, or before the first line: nothing is listed.
    if (!std::filesystem::exists(dir / "recording.json") ||
        std::filesystem::file_size(dir / "frames.jsonl") == 0)
      continue;
    const RecordingReader reader(dir);
    for (std::size_t i = 0; i < reader.size(); ++i) {
      const Frame f = reader.load(i);
      const Frame expected = numbered_frame(static_cast<std::int64_t>(i));
      ASSERT_EQ(cv::norm(f.left, expected.left, cv::NORM_INF), 0) << "run " << run << " frame " << i;
      ASSERT_EQ(cv::norm(f.right, expected.right, cv::NORM_INF), 0) << "run " << run << " frame " << i;
    }
    total_listed += reader.size();
  }
  // Most kills land mid-recording, after some frames.
  EXPECT_GT(total_listed, 50u);
  std::cout << total_listed << " listed frames checked in 50 kills\n";
}

TEST(RecordingWriter, WithThreadsEveryFrameIsListedInOrderByFlush) {
  TempDir tmp;
  {
    RecordingWriter w(tmp.path(), small_rig(false), RecordingWriteOptions{true, 1, 3});
    for (std::int64_t k = 0; k < 40; ++k) w.write(numbered_frame(k));
    EXPECT_LE(w.frames_written(), 40u);
    w.flush();
    EXPECT_EQ(w.frames_written(), 40u);
    w.write(numbered_frame(40));
  }  // the destructor lists the last one
  const RecordingReader reader(tmp.path());
  ASSERT_EQ(reader.size(), 41u);
  for (std::size_t i = 0; i < reader.size(); ++i) {
    const Frame f = reader.load(i);
    EXPECT_EQ(f.index, static_cast<std::int64_t>(i));
    EXPECT_EQ(cv::norm(f.left, numbered_frame(static_cast<std::int64_t>(i)).left, cv::NORM_INF), 0) << i;
    EXPECT_EQ(*f.exposure.exposure_us, 1000.0 + static_cast<double>(i));
  }
}

TEST(RecordingWriter, WithThreadsAFailingImageLeavesOnlyItsFrameOut) {
  TempDir tmp;
  RecordingWriter w(tmp.path(), small_rig(false), RecordingWriteOptions{true, 1, 2});
  w.write(numbered_frame(0));
  w.flush();
  // The right view's next image name is taken by a directory: its rename fails.
  std::filesystem::create_directories(tmp.path() / "right" / "000001.png" / "x");
  w.write(numbered_frame(1));
  EXPECT_THROW(
      {
        w.write(numbered_frame(2));
        w.flush();
      },
      InputError);
  w.flush();  // frame 2 was queued behind the failure and is listed now
  const RecordingReader reader(tmp.path());
  ASSERT_EQ(reader.size(), 2u);
  EXPECT_EQ(reader.entries()[1].index, 2);
}

TEST(RecordingWriter, AnUnwritableDirectoryIsAClearError) {
  if (geteuid() == 0) {
    // root writes anywhere; a path under a regular file cannot be created by anyone.
    TempDir tmp;
    std::ofstream(tmp.path() / "file") << "x";
    EXPECT_THROW(
        RecordingWriter(tmp.path() / "file" / "rec", small_rig(false), RecordingWriteOptions{true, 1}),
        InputError);
    return;
  }
  EXPECT_THROW(RecordingWriter("/proc/probeless-rec", small_rig(false), RecordingWriteOptions{true, 1}),
               InputError);
}
