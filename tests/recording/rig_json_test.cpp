#include "probeless/recording.hpp"
#include "recording/recording_fixture.hpp"

#include <gmock/gmock.h>

using namespace probeless;
using ::testing::HasSubstr;

namespace {

std::string error_of(const std::string& text) {
  try {
    parse_rig_json(text, "rec/recording.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string fixture_with(const std::string& from, const std::string& to) {
  std::string rig = test::kRigJson;
  const auto at = rig.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return rig.replace(at, from.size(), to);
}

}  // namespace

TEST(ParseRigJson, ReadsTheFixture) {
  const Rig rig = parse_rig_json(test::kRigJson, "recording.json");
  EXPECT_EQ(rig.camera.model, "test");
  EXPECT_TRUE(rig.camera.rectified);
  EXPECT_EQ(rig.camera.width, 8);
  ASSERT_TRUE(rig.disparity);
  EXPECT_EQ(rig.disparity->scale, 256.0);
}

TEST(ParseRigJson, RoundTripsThroughRigToJson) {
  const Rig rig = parse_rig_json(test::kRigJson, "recording.json");
  const Rig again = parse_rig_json(rig_to_json(rig), "recording.json");
  EXPECT_EQ(again.camera.fx, rig.camera.fx);
  EXPECT_EQ(again.site.latitude_deg, rig.site.latitude_deg);
}

TEST(ParseRigJson, OverflowingNumberNamesFileAndKey) {
  const std::string err = error_of(fixture_with("\"fx\": 10.0", "\"fx\": 1e999"));
  EXPECT_THAT(err, HasSubstr("rec/recording.json:"));
  EXPECT_THAT(err, HasSubstr("camera.fx: number overflow parsing '1e999'"));
}

// Found by fuzz_recording_json: optional keys of the wrong type escaped as
// nlohmann::type_error ("type must be boolean, but is number"), naming nothing.
TEST(ParseRigJson, OptionalKeysOfTheWrongTypeNameTheKey) {
  EXPECT_THAT(error_of(fixture_with("\"rectified\": true", "\"rectified\": 10.0")),
              HasSubstr("rec/recording.json: camera.rectified: expected true or false"));
  EXPECT_THAT(error_of(fixture_with("\"model\": \"test\"", "\"model\": [1]")),
              HasSubstr("rec/recording.json: camera.model: expected a string"));
}

TEST(ParseRigJson, OptionalKeysMayBeLeftOut) {
  const Rig rig = parse_rig_json(fixture_with("\"model\": \"test\", ", ""), "recording.json");
  EXPECT_EQ(rig.camera.model, "");
}
