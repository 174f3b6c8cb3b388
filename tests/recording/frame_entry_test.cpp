#include "probeless/recording.hpp"

#include <gmock/gmock.h>

using namespace probeless;
using ::testing::HasSubstr;

namespace {

std::string error_of(const std::string& line) {
  try {
    parse_frame_entry(line, "rec/frames.jsonl", 4);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ParseFrameEntry, ReadsEveryKey) {
  const FrameEntry e = parse_frame_entry(
      R"({"index": 3, "t": "2009-05-12T11:30:00.250Z", "left": "left/3.png", "right": "right/3.png",)"
      R"( "disparity": "disparity/3.png", "pan_deg": 12.5, "tilt_deg": -3.0, "later_key": 1,)"
      R"( "exposure_us": 8000, "gain_db": 2.5})",
      "frames.jsonl", 4);
  EXPECT_EQ(e.index, 3);
  EXPECT_EQ(e.line, 4);
  EXPECT_EQ(format_iso8601_utc(e.t), "2009-05-12T11:30:00.250Z");
  EXPECT_EQ(e.left, "left/3.png");
  EXPECT_EQ(e.disparity, "disparity/3.png");
  EXPECT_EQ(e.pan_deg, 12.5);
  EXPECT_EQ(e.tilt_deg, -3.0);
  EXPECT_EQ(e.exposure_us, 8000.0);
  EXPECT_EQ(e.gain_db, 2.5);
}

TEST(ParseFrameEntry, OptionalKeysMayBeNullOrAbsent) {
  const FrameEntry e = parse_frame_entry(
      R"({"index": 0, "t": "2009-05-12T11:30:00Z", "left": "l.png", "right": "r.png", "pan_deg": null})",
      "frames.jsonl", 1);
  EXPECT_FALSE(e.disparity);
  EXPECT_FALSE(e.pan_deg);
  EXPECT_FALSE(e.tilt_deg);
  EXPECT_FALSE(e.exposure_us);
  EXPECT_FALSE(e.gain_db);
}

TEST(ParseFrameEntry, ErrorsNameFileLineAndKey) {
  const std::string ok_tail = R"(, "left": "l.png", "right": "r.png"})";
  EXPECT_THAT(error_of("[1]"), HasSubstr("rec/frames.jsonl:4: expected one JSON object"));
  EXPECT_THAT(error_of(R"({"index": 1.5, "t": "2009-05-12T11:30:00Z")" + ok_tail),
              HasSubstr("rec/frames.jsonl:4: index"));
  EXPECT_THAT(error_of(R"({"index": 1, "t": "2009-05-12 11:30")" + ok_tail), HasSubstr("frames.jsonl:4: t:"));
  EXPECT_THAT(error_of(R"({"index": 1, "t": "2009-05-12T11:30:00Z", "pan_deg": "x")" + ok_tail),
              HasSubstr("frames.jsonl:4: pan_deg: expected a number"));
  EXPECT_THAT(error_of(R"({"index": 1, "t": "2009-05-12T11:30:00Z", "tilt_deg": -1e999)" + ok_tail),
              HasSubstr("frames.jsonl:4: tilt_deg: number overflow"));
  EXPECT_THAT(error_of(R"({"index": 1, "t": "2009-05-12T11:30:00Z", "exposure_us": 0)" + ok_tail),
              HasSubstr("frames.jsonl:4: exposure_us: must be > 0"));
}

TEST(ParseFrameEntry, PathsMustStayInsideTheRecording) {
  const std::string head = R"({"index": 0, "t": "2009-05-12T11:30:00Z", "right": "r.png", "left": )";
  EXPECT_THAT(error_of(head + R"("/etc/passwd"})"), HasSubstr("left: must be a relative path"));
  EXPECT_THAT(error_of(head + R"("left/../../x.png"})"), HasSubstr("left: must not contain \"..\""));
  EXPECT_THAT(error_of(head + R"(""})"), HasSubstr("left: must be a relative path"));
  EXPECT_EQ(parse_frame_entry(head + R"("left/..x.png"})", "f", 1).left, "left/..x.png");
}
