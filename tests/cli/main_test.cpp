#include "cli/cli_process.hpp"
#include "probeless/exit_codes.hpp"
#include "test_support.hpp"

namespace probeless::test {
namespace {

TEST(Main, VersionPrintsTheRelease) {
  TempDir tmp;
  const auto [code, out] = run_cli({"--version"}, tmp.path() / "log");
  EXPECT_EQ(code, kExitOk);
  EXPECT_EQ(out, std::string("probeless ") + PROBELESS_TEST_VERSION + "\n");
}

TEST(Main, UsageErrorsExit64) {
  TempDir tmp;
  EXPECT_EQ(run_cli({"frobnicate"}, tmp.path() / "a").first, kExitUsage);
  EXPECT_EQ(run_cli({"replay", "/nonexistent-dir"}, tmp.path() / "b").first, kExitUsage);
  EXPECT_EQ(run_cli({}, tmp.path() / "c").first, kExitUsage);
}

}  // namespace
}  // namespace probeless::test
