#include "service/startup.hpp"

#include "drivers/tiny_recording.hpp"
#include "test_support.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

namespace probeless::service {
namespace {

using ::testing::HasSubstr;

ServiceConfig parse(const std::string& text) {
  return parse_service_config(toml::parse(std::string_view(text), std::string_view("s.toml")), "s.toml");
}

// The StartupError of checking `config` (everything, source included).
StartupError failure_of(const ServiceConfig& config) {
  try {
    check_startup(config);
  } catch (const StartupError& e) {
    return e;
  }
  ADD_FAILURE() << "the config passed";
  return StartupError(kExitOk, "");
}

struct StartupTest : ::testing::Test {
  test::TempDir tmp;
  std::string recording() {
    const auto dir = tmp.path() / "rec";
    if (!std::filesystem::exists(dir)) test::write_tiny_recording(dir, 3);
    return dir.string();
  }
  ServiceConfig with_recording(const std::string& text) {
    return parse("[source]\npath = \"" + recording() + "\"\n" + text);
  }
};

TEST_F(StartupTest, AConfigThatStartsPasses) {
  EXPECT_NO_THROW(check_startup(with_recording("[site]\nlatitude = \"48d12'N\"\nlongitude = 16.4\n")));
}

// The position is parsed with the file (so the error has its line), not only
// when the pipeline is built.
TEST_F(StartupTest, ASiteThatDoesNotParseIsAnErrorWithItsLine) {
  try {
    with_recording("[site]\n\nlatitude = \"garbage\"\nlongitude = 16.4\n");
    ADD_FAILURE() << "parsed";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("s.toml:5: [site] latitude: cannot read position"));
  }
  EXPECT_THROW(with_recording("[site]\nlongitude = 16.4\n"), InputError) << "longitude without latitude";
}

TEST_F(StartupTest, ASocketPathLongerThanTheKernelTakesIsAConfigError) {
  const std::string path = "/tmp/" + std::string(200, 's') + ".sock";
  const StartupError e = failure_of(with_recording("[service]\nsocket = \"" + path + "\"\n"));
  EXPECT_EQ(e.code(), kExitConfig);
  EXPECT_THAT(e.what(), HasSubstr("[service] socket: the path is 210 bytes"));
  EXPECT_THAT(e.what(), HasSubstr("at most " + std::to_string(max_unix_socket_path())));
}

TEST_F(StartupTest, ATcpAddressThatDoesNotResolveIsAConfigError) {
  const StartupError e =
      failure_of(with_recording("[service]\ntcp_address = \"no such host..\"\ntcp_port = 2950\n"));
  EXPECT_EQ(e.code(), kExitConfig);
  EXPECT_THAT(e.what(), HasSubstr("tcp_address \"no such host..\""));
}

TEST_F(StartupTest, AnInvalidPipelineKnobIsAConfigError) {
  const StartupError e = failure_of(with_recording("[pipeline.disparity]\nprocessing_scale = 0.3\n"));
  EXPECT_EQ(e.code(), kExitConfig);
  EXPECT_THAT(e.what(), HasSubstr("processing_scale"));
}

TEST_F(StartupTest, AKindThatIsNotBuiltInNamesTheBuiltInOnes) {
  try {
    parse("[source]\n\nkind = \"gige\"\n");
    ADD_FAILURE() << "parsed";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("s.toml:3: [source] kind: \"gige\" is not built into"));
    EXPECT_THAT(e.what(), HasSubstr("replay"));
  }
}

TEST_F(StartupTest, NoRecordingToReplaySaysWhatToSet) {
  const StartupError e = failure_of(parse(""));
  EXPECT_EQ(e.code(), kExitConfig);
  EXPECT_THAT(e.what(), HasSubstr("[source] path"));
}

TEST_F(StartupTest, AMissingOrBrokenRecordingIsNoInput) {
  EXPECT_EQ(failure_of(parse("[source]\npath = \"/nonexistent-recording\"\n")).code(), kExitNoInput);
  const std::string dir = recording();
  std::ofstream(std::filesystem::path(dir) / "recording.json") << "{\"camera\": ";
  const StartupError e = failure_of(with_recording(""));
  EXPECT_EQ(e.code(), kExitNoInput);
  EXPECT_THAT(e.what(), HasSubstr("recording.json"));
}

}  // namespace
}  // namespace probeless::service
