// --preset, --config and --threads resolved into one pipeline config: a knob
// the file sets wins over the preset however the preset was chosen.
#include "cli/pipeline_options.hpp"
#include "probeless/error.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <fstream>

namespace probeless::cli {
namespace {

std::string write_config(const test::TempDir& dir, const std::string& text) {
  const std::string path = (dir.path() / "probeless.toml").string();
  std::ofstream(path) << text;
  return path;
}

TEST(PipelineOptions, NothingGivenIsBalanced) {
  const PipelineConfig c = PipelineOptions{}.resolve();
  EXPECT_EQ(c.preset, "balanced");
  EXPECT_EQ(c.gather_directions, preset_config("balanced").gather_directions);
}

TEST(PipelineOptions, ThePresetAloneIsThatPreset) {
  PipelineOptions o;
  o.preset = "accurate";
  const PipelineConfig c = o.resolve();
  EXPECT_EQ(c.preset, "accurate");
  EXPECT_EQ(c.gather_directions, preset_config("accurate").gather_directions);
}

TEST(PipelineOptions, TheFilesKnobsWinOverTheCommandLinesPreset) {
  test::TempDir dir;
  PipelineOptions o;
  o.preset = "accurate";
  o.config_file =
      write_config(dir, "[pipeline]\npreset = \"fast\"\n[pipeline.estimate]\ngather_directions = 24\n");
  const PipelineConfig c = o.resolve();
  EXPECT_EQ(c.preset, "accurate");     // --preset replaces the file's preset ...
  EXPECT_EQ(c.gather_directions, 24);  // ... and the file's own knob still applies
  EXPECT_EQ(c.vsky_directions, preset_config("accurate").vsky_directions);
}

TEST(PipelineOptions, APresetGivenToAFileWithoutAPipelineTableStillApplies) {
  test::TempDir dir;
  PipelineOptions o;
  o.preset = "fast";
  o.config_file = write_config(dir, "[site]\nlatitude = 48.2\n");
  EXPECT_EQ(o.resolve().preset, "fast");
}

TEST(PipelineOptions, TheFilesPresetAppliesWithoutOneOnTheCommandLine) {
  test::TempDir dir;
  PipelineOptions o;
  o.config_file = write_config(dir, "[pipeline]\npreset = \"fast\"\n");
  o.threads = 1;
  const PipelineConfig c = o.resolve();
  EXPECT_EQ(c.preset, "fast");
  EXPECT_EQ(c.threads, 1);
}

TEST(PipelineOptions, APipelineThatIsNoTableIsAnErrorNamingTheFile) {
  test::TempDir dir;
  PipelineOptions o;
  o.preset = "fast";
  o.config_file = write_config(dir, "pipeline = 3\n");
  try {
    o.resolve();
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("probeless.toml"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace probeless::cli
