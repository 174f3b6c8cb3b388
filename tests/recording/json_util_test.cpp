#include "recording/json_util.hpp"

#include <gmock/gmock.h>

using namespace probeless;
using ::testing::HasSubstr;

TEST(OptionalValues, AbsentKeysTakeTheFallbackAndWrongTypesAreErrors) {
  const JsonContext ctx{"recording.json", 0, "camera."};
  const auto obj = nlohmann::json::parse(R"({"model": 5, "rectified": 1, "name": "x", "flag": false})");
  EXPECT_EQ(optional_string(obj, "missing", "fallback", ctx), "fallback");
  EXPECT_EQ(optional_string(obj, "name", "fallback", ctx), "x");
  EXPECT_TRUE(optional_bool(obj, "missing", true, ctx));
  EXPECT_FALSE(optional_bool(obj, "flag", true, ctx));
  EXPECT_THROW(optional_string(obj, "model", "", ctx), InputError);
  try {
    optional_bool(obj, "rectified", true, ctx);
    ADD_FAILURE() << "a number is not a bool";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("recording.json: camera.rectified: expected true or false, got 1"));
  }
}
