#include "probeless/source_registry.hpp"

#include "drivers/tiny_recording.hpp"
#include "probeless/error.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

namespace probeless {
namespace {

SourceSpec spec_of(const std::string& kind) {
  SourceSpec s;
  s.kind = kind;
  return s;
}

TEST(SourceRegistry, ReplayIsBuiltInAndListed) {
  ASSERT_NE(find_source_kind("replay"), nullptr);
  EXPECT_EQ(built_in_source_names().rfind("replay", 0), 0u);
  EXPECT_NE(list_sources().find("replay: a recording"), std::string::npos);
  EXPECT_NE(list_sources().find("encoders usb: "), std::string::npos);
  EXPECT_NE(list_sources().find("encoders gpio: "), std::string::npos);
}

TEST(SourceRegistry, AnUnknownKindNamesTheBuiltInOnes) {
  try {
    check_source("gige", {}, "probeless.toml", 3);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("probeless.toml"), std::string::npos) << what;
    EXPECT_NE(what.find(":3"), std::string::npos) << what;
    EXPECT_NE(
        what.find("\"gige\" is not built into this program (built-in kinds: " + built_in_source_names()),
        std::string::npos)
        << what;
  }
}

TEST(SourceRegistry, ABackEndRejectsUnknownKeysInItsOwnTable) {
  try {
    check_source("replay", toml::parse("\n\nspeed = 2\n"), "p.toml", 1);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("p.toml:3: [source.replay] speed: unknown key"), std::string::npos)
        << e.what();
  }
}

TEST(SourceRegistry, MakesAReplaySourceBehindTheCommonInterface) {
  SourceSpec s = spec_of("replay");
  EXPECT_THROW(
      {
        try {
          make_source(s, "", {});
        } catch (const std::invalid_argument& e) {  // a config error (exit 78)
          EXPECT_NE(std::string(e.what()).find("no recording to replay"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  test::TempDir dir;
  test::write_tiny_recording(dir.path(), 3);
  s.path = dir.path().string();
  s.max_rate = true;
  std::unique_ptr<FrameSource> source = make_source(s, "", {});
  EXPECT_EQ(source->describe().rfind("replay ", 0), 0u);
  int n = 0;
  while (source->next()) ++n;
  EXPECT_EQ(n, 3);
  EXPECT_EQ(source->stats().frames, 3u);
  EXPECT_EQ(source->state(), SourceState::Finished);
}

TEST(SourceRegistry, EncodersGoWithLiveSourcesOnly) {
  test::TempDir dir;
  test::write_tiny_recording(dir.path(), 1);
  SourceSpec s = spec_of("replay");
  s.path = dir.path().string();
  s.encoders = toml::parse("[pan]\nusb = \"1209:7050\"\n");
  try {
    make_source(s, "p.toml", {});
    FAIL() << "made";
  } catch (const std::invalid_argument& e) {  // a config error (exit 78)
    EXPECT_NE(std::string(e.what()).find("the replay source takes no encoders"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace probeless
