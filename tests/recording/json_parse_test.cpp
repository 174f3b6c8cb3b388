#include "recording/json_util.hpp"

#include <gmock/gmock.h>

using namespace probeless;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

std::string error_of(const std::string& text, int base_line = 0) {
  try {
    parse_json_text(text, "recording.json", base_line);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ParseJsonText, ReturnsTheDocument) {
  const auto doc = parse_json_text(R"({"a": [1, {"b": 2.5}], "c": "x"})", "f.json", 0);
  EXPECT_EQ(doc["a"][1]["b"].get<double>(), 2.5);
  EXPECT_EQ(doc["c"], "x");
}

// A number beyond a double's range is an error of the parser, not a syntax
// error: it used to escape as nlohmann's bare "number overflow parsing '1e999'".
TEST(ParseJsonText, NumberOverflowNamesFileLineAndKey) {
  const std::string err = error_of("{\n  \"camera\": {\n    \"width\": 8,\n    \"fx\": 1e999\n  }\n}");
  EXPECT_THAT(err, HasSubstr("recording.json:4: camera.fx: number overflow parsing '1e999'"));
  EXPECT_THAT(err, Not(HasSubstr("json.exception")));
}

TEST(ParseJsonText, NumberOverflowInAnArrayNamesTheElement) {
  EXPECT_THAT(error_of(R"({"pose": {"R_world_from_camera": [1, 0, -1e400]}})"),
              HasSubstr("recording.json:1: pose.R_world_from_camera[2]: number overflow"));
  EXPECT_THAT(error_of(R"({"m": [[1, 2], [3, 1e999]]})"), HasSubstr("m[1][1]: number overflow"));
}

TEST(ParseJsonText, NumberOverflowInAFramesLineNamesThatLine) {
  EXPECT_THAT(error_of(R"({"index": 0, "pan_deg": 2e308})", 12),
              HasSubstr("recording.json:12: pan_deg: number overflow"));
}

TEST(ParseJsonText, SyntaxErrorNamesTheLine) {
  const std::string err = error_of("{\n\"a\": 1,\n}");
  EXPECT_THAT(err, HasSubstr("recording.json:3: invalid JSON: "));
  EXPECT_THAT(err, HasSubstr("unexpected '}'"));
  EXPECT_THAT(error_of("[1, 2", 5), HasSubstr("recording.json:5: invalid JSON"));
  EXPECT_THAT(error_of(""), HasSubstr("recording.json:1: invalid JSON"));
}
