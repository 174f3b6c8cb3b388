#include "cli/cli_process.hpp"
#include "drivers/tiny_recording.hpp"
#include "probeless/exit_codes.hpp"
#include "test_support.hpp"

#include <fstream>

namespace probeless::test {
namespace {

TEST(ReplayCommand, AReadableRecordingFinishesWithZero) {
  TempDir tmp;
  write_tiny_recording(tmp.path() / "rec", 3);
  const auto [code, out] = run_cli({"replay", (tmp.path() / "rec").string(), "--json"}, tmp.path() / "log");
  EXPECT_EQ(code, kExitOk) << out;
  EXPECT_NE(out.find("\"frame_index\":2"), std::string::npos) << out;
}

// Every image is narrower than recording.json says: nothing was replayed, and
// the exit code says so.
TEST(ReplayCommand, NoUsableFrameIsNoInput) {
  TempDir tmp;
  const auto dir = tmp.path() / "rec";
  write_tiny_recording(dir, 3);
  ASSERT_TRUE(widen_camera_past_the_images(dir));
  const auto [code, out] = run_cli({"replay", dir.string()}, tmp.path() / "log");
  EXPECT_EQ(code, kExitNoInput) << out;
  EXPECT_NE(out.find("no usable frame"), std::string::npos) << out;
}

TEST(ReplayCommand, AMalformedIndexIsNoInputAndNamesTheLine) {
  TempDir tmp;
  const auto dir = tmp.path() / "rec";
  write_tiny_recording(dir, 2);
  std::ofstream(dir / "frames.jsonl", std::ios::app) << "{\"index\": 2, \"t\": \"later\"}\n";
  const auto [code, out] = run_cli({"replay", dir.string()}, tmp.path() / "log");
  EXPECT_EQ(code, kExitNoInput) << out;
  EXPECT_NE(out.find("frames.jsonl:3"), std::string::npos) << out;
}

}  // namespace
}  // namespace probeless::test
