#include "probeless/recording.hpp"
#include "recording/recording_fixture.hpp"

#include <gmock/gmock.h>

using namespace probeless;
using namespace probeless::test;
using ::testing::HasSubstr;

namespace {

std::string error_of(const std::filesystem::path& dir, bool load_all = false) {
  try {
    RecordingReader r(dir);
    if (load_all)
      for (std::size_t i = 0; i < r.size(); ++i) r.load(i);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(RecordingReader, ReadsTheSmallRecording) {
  TempDir tmp;
  write_small_recording(tmp.path());
  RecordingReader r(tmp.path());
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r.rig().camera.width, 8);
  EXPECT_DOUBLE_EQ(r.rig().camera.baseline_m, 0.1);
  EXPECT_EQ(r.rig().camera.response.kind, CameraResponse::Kind::Srgb);
  ASSERT_TRUE(r.rig().disparity);
  const Frame f0 = r.load(0);
  EXPECT_EQ(f0.left.type(), CV_8UC3);
  EXPECT_EQ(f0.left.at<cv::Vec3b>(0, 0), cv::Vec3b(200, 100, 0));  // RGB in memory
  ASSERT_FALSE(f0.disparity.empty());
  EXPECT_TRUE(std::isnan(f0.disparity.at<float>(0, 0)));
  EXPECT_FLOAT_EQ(f0.disparity.at<float>(1, 1), 4.0f);
  const Frame f1 = r.load(1);
  EXPECT_TRUE(f1.disparity.empty());
  EXPECT_DOUBLE_EQ(*f1.pan_deg, 12.5);
  EXPECT_DOUBLE_EQ(*f1.tilt_deg, -3.0);
  EXPECT_EQ(seconds_between(f0.t, f1.t), 0.25);
}

TEST(RecordingReader, NonIncreasingTimeNamesFileAndLine) {
  TempDir tmp;
  write_small_recording(tmp.path());
  write_text(tmp.path() / "frames.jsonl",
             "{\"index\": 0, \"t\": \"2009-05-12T11:30:00.000Z\", \"left\": \"left/000000.png\", \"right\": "
             "\"right/000000.png\"}\n"
             "{\"index\": 1, \"t\": \"2009-05-12T11:30:00.000Z\", \"left\": \"left/000001.png\", \"right\": "
             "\"right/000001.png\"}\n");
  const auto err = error_of(tmp.path());
  EXPECT_THAT(err, HasSubstr("frames.jsonl:2"));
  EXPECT_THAT(err, HasSubstr("strictly increase"));
}

TEST(RecordingReader, MalformedJsonLineNamesLine) {
  TempDir tmp;
  write_small_recording(tmp.path());
  write_text(tmp.path() / "frames.jsonl",
             "{\"index\": 0, \"t\": \"2009-05-12T11:30:00.000Z\", \"left\": \"left/000000.png\", \"right\": "
             "\"right/000000.png\"}\n"
             "\n"
             "{\"index\": 1, \"t\": \n");
  EXPECT_THAT(error_of(tmp.path()), HasSubstr("frames.jsonl:3: invalid JSON"));
}

TEST(RecordingReader, UnknownVersionIsAnError) {
  TempDir tmp;
  write_small_recording(tmp.path());
  std::string rig = kRigJson;
  rig.replace(rig.find("\"version\": 1"), 12, "\"version\": 2");
  write_text(tmp.path() / "recording.json", rig);
  const auto err = error_of(tmp.path());
  EXPECT_THAT(err, HasSubstr("recording.json"));
  EXPECT_THAT(err, HasSubstr("version"));
}

TEST(RecordingReader, MissingImageNamesFrameLine) {
  TempDir tmp;
  write_small_recording(tmp.path());
  std::filesystem::remove(tmp.path() / "right" / "000001.png");
  EXPECT_THAT(error_of(tmp.path(), true), HasSubstr("frames.jsonl:2: image"));
}

TEST(RecordingReader, CorruptImageNamesTheImage) {
  TempDir tmp;
  write_small_recording(tmp.path());
  write_text(tmp.path() / "left" / "000001.png", "not a png at all");
  EXPECT_THAT(error_of(tmp.path(), true), HasSubstr("left/000001.png: unreadable or corrupt"));
}

TEST(RecordingReader, SizeMismatchIsAnError) {
  TempDir tmp;
  write_small_recording(tmp.path());
  probeless::write_png(tmp.path() / "right" / "000000.png", cv::Mat(6, 9, CV_8UC3, cv::Scalar::all(1)));
  EXPECT_THAT(error_of(tmp.path(), true), HasSubstr("9x6"));
}

TEST(RecordingReader, AGreyLeftImageIsAnErrorAGreyRightOneIsNot) {
  TempDir tmp;
  write_small_recording(tmp.path());
  probeless::write_png(tmp.path() / "right" / "000000.png", cv::Mat(6, 8, CV_8UC1, cv::Scalar::all(9)));
  EXPECT_EQ(error_of(tmp.path(), true), "");
  probeless::write_png(tmp.path() / "left" / "000001.png", cv::Mat(6, 8, CV_8UC1, cv::Scalar::all(9)));
  EXPECT_THAT(error_of(tmp.path(), true), HasSubstr("left/000001.png: the left image is greyscale"));
}

TEST(RecordingReader, MissingKeysAndBadValuesNameTheKey) {
  TempDir tmp;
  write_small_recording(tmp.path());
  std::string rig = kRigJson;
  rig.replace(rig.find("\"fx\": 10.0"), 10, "\"fx\": -1.0");
  write_text(tmp.path() / "recording.json", rig);
  EXPECT_THAT(error_of(tmp.path()), HasSubstr("camera.fx"));
  write_text(tmp.path() / "recording.json", "{\"format\": \"illum-recording\", \"version\": 1}");
  EXPECT_THAT(error_of(tmp.path()), HasSubstr("camera: missing"));
  write_text(tmp.path() / "recording.json", "[1, 2");
  EXPECT_THAT(error_of(tmp.path()), HasSubstr("invalid JSON"));
}

TEST(RecordingReader, PathsMayNotEscapeTheRecording) {
  TempDir tmp;
  write_small_recording(tmp.path());
  write_text(tmp.path() / "frames.jsonl",
             "{\"index\": 0, \"t\": \"2009-05-12T11:30:00.000Z\", \"left\": \"../../etc/passwd\", \"right\": "
             "\"right/000000.png\"}\n");
  EXPECT_THAT(error_of(tmp.path()), HasSubstr("frames.jsonl:1: left"));
}

TEST(RecordingReader, EmptyOrMissingIndex) {
  TempDir tmp;
  write_small_recording(tmp.path());
  write_text(tmp.path() / "frames.jsonl", "");
  EXPECT_THAT(error_of(tmp.path()), HasSubstr("no frames"));
  std::filesystem::remove(tmp.path() / "frames.jsonl");
  EXPECT_THAT(error_of(tmp.path()), HasSubstr("frames.jsonl: missing"));
  EXPECT_THAT(error_of(tmp.path() / "nope"), HasSubstr("not a recording directory"));
}

TEST(RecordingReader, ReadsTheCourtyardDemoIndex) {
  PROBELESS_REQUIRE_DEMO(demo);
  RecordingReader r(demo);
  EXPECT_EQ(r.size(), 14u);
  EXPECT_NEAR(r.rig().camera.fx, 492.756777, 1e-6);
  EXPECT_FALSE(r.rig().disparity);
  const Frame f = r.load(13);
  EXPECT_EQ(f.left.size(), cv::Size(640, 480));
}
