// `probeless record`, run as a user would.
#include "drivers/tiny_recording.hpp"
#include "probeless/recording.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace probeless {
namespace {

struct ToolRun {
  int status = -1;
  std::string out;
};

ToolRun probeless_tool(const std::string& args) {
  const auto tool = std::filesystem::path(PROBELESS_BINARY_DIR) / "src" / "cli" / "probeless";
  ToolRun r;
  FILE* pipe = popen((tool.string() + " " + args + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), pipe)) r.out += buf.data();
  r.status = pclose(pipe);
  return r;
}

TEST(RecordCommand, RecordsTheSourcesFramesExactly) {
  test::TempDir tmp;
  test::write_tiny_recording(tmp.path() / "in", 5);
  const ToolRun r = probeless_tool("record " + (tmp.path() / "out").string() + " --replay " +
                                   (tmp.path() / "in").string() + " --frames 3");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("3 frames written"), std::string::npos) << r.out;
  const RecordingReader in(tmp.path() / "in"), out(tmp.path() / "out");
  ASSERT_EQ(out.size(), 3u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Frame a = in.load(i), b = out.load(i);
    EXPECT_EQ(a.t, b.t);
    EXPECT_EQ(cv::norm(a.left, b.left, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(a.right, b.right, cv::NORM_INF), 0);
  }
}

TEST(RecordCommand, AnUnknownSourceKindIsAClearError) {
  test::TempDir tmp;
  { std::ofstream(tmp.path() / "p.toml") << "[source]\nkind = \"gige\"\n"; }
  const ToolRun r = probeless_tool("record " + (tmp.path() / "out").string() + " --config " +
                                   (tmp.path() / "p.toml").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("p.toml:2: [source] kind: \"gige\" is not built into this program"), std::string::npos)
      << r.out;
}

}  // namespace
}  // namespace probeless
