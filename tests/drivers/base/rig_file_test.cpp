#include "base/rig_file.hpp"

#include "probeless/error.hpp"
#include "recording/recording_fixture.hpp"

#include <gmock/gmock.h>

namespace probeless::drivers {
namespace {

using ::testing::HasSubstr;

TEST(RigFile, ReadsTheRigTheSettingNames) {
  test::TempDir dir;
  const auto path = dir.path() / "rig.json";
  test::write_text(path, test::kRigJson);
  const Rig rig = load_rig_file(path.string(), "[source.v4l2] rig");
  EXPECT_EQ(rig.camera.model, "test");
  EXPECT_EQ(rig.camera.width, 8);
}

TEST(RigFile, AMissingFileNamesTheFileAndTheSetting) {
  test::TempDir dir;
  const auto path = (dir.path() / "absent.json").string();
  try {
    load_rig_file(path, "[source.aravis] rig");
    FAIL() << "a missing rig file was read";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("absent.json"));
    EXPECT_THAT(e.what(), HasSubstr("[source.aravis] rig"));
  }
}

TEST(RigFile, AMalformedFileNamesTheFile) {
  test::TempDir dir;
  const auto path = dir.path() / "bad.json";
  test::write_text(path, "{\"camera\": ");
  try {
    load_rig_file(path.string(), "[source.v4l2] rig");
    FAIL() << "a truncated rig file was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.json"));
  }
}

}  // namespace
}  // namespace probeless::drivers
