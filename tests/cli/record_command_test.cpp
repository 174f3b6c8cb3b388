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

#include "build_paths.hpp"

namespace probeless {
namespace {

struct ToolRun {
  int status = -1;
  std::string out;
};

ToolRun probeless_tool(const std::string& args) {
  const auto tool = probeless::test::binary_dir() / "src" / "cli" / "probeless";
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

// Noise frames with angles, so every pixel and field must survive the round trip.
void write_noisy_recording(const std::filesystem::path& dir, int frames) {
  RecordingWriter writer(dir, test::tiny_rig());
  const TimePoint t0 = *parse_iso8601_utc("2024-04-18T08:00:00.000Z");
  cv::RNG rng(14);
  for (int i = 0; i < frames; ++i) {
    Frame f;
    f.index = 100 + i;
    f.t = t0 + std::chrono::milliseconds(40 * i);
    f.left = cv::Mat(6, 8, CV_8UC3);
    rng.fill(f.left, cv::RNG::UNIFORM, 0, 256);
    f.right = cv::Mat(6, 8, CV_8UC3);
    rng.fill(f.right, cv::RNG::UNIFORM, 0, 256);
    f.pan_deg = 10.0 + i;
    f.tilt_deg = -5.0 * i;
    writer.write(f);
  }
}

TEST(RecordCommand, ARecordedStreamReplaysIdentically) {
  test::TempDir tmp;
  write_noisy_recording(tmp.path() / "in", 7);
  const ToolRun r =
      probeless_tool("record " + (tmp.path() / "out").string() + " --replay " + (tmp.path() / "in").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("7 frames written"), std::string::npos) << r.out;
  const RecordingReader in(tmp.path() / "in"), out(tmp.path() / "out");
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Frame a = in.load(i), b = out.load(i);
    EXPECT_EQ(a.index, b.index);
    EXPECT_EQ(a.t, b.t);
    EXPECT_EQ(a.pan_deg, b.pan_deg);
    EXPECT_EQ(a.tilt_deg, b.tilt_deg);
    EXPECT_EQ(cv::norm(a.left, b.left, cv::NORM_INF), 0) << "frame " << i;
    EXPECT_EQ(cv::norm(a.right, b.right, cv::NORM_INF), 0) << "frame " << i;
  }
}

// Record mode's level 0 stores the pixels: a flat image's PNG is then at
// least its raw size (any compression level above 0 shrinks it to a few bytes).
TEST(RecordCommand, WritesStoredPngsAsRecordModeDoes) {
  test::TempDir tmp;
  test::write_tiny_recording(tmp.path() / "in", 3);
  const ToolRun r =
      probeless_tool("record " + (tmp.path() / "out").string() + " --replay " + (tmp.path() / "in").string());
  ASSERT_EQ(r.status, 0) << r.out;
  const RecordingReader out(tmp.path() / "out");
  ASSERT_EQ(out.size(), 3u);
  for (const FrameEntry& e : out.entries())
    EXPECT_GE(std::filesystem::file_size(tmp.path() / "out" / e.left), 8u * 6u * 3u) << e.left;
  const ToolRun small = probeless_tool("record " + (tmp.path() / "small").string() + " --replay " +
                                       (tmp.path() / "in").string() + " --png-level 9");
  ASSERT_EQ(small.status, 0) << small.out;
  const RecordingReader s(tmp.path() / "small");
  EXPECT_LT(std::filesystem::file_size(tmp.path() / "small" / s.entries()[0].left),
            std::filesystem::file_size(tmp.path() / "out" / out.entries()[0].left));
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
