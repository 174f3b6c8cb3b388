#include "service/recording_source.hpp"

#include "drivers/tiny_recording.hpp"
#include "probeless/pipeline.hpp"
#include "probeless/pipeline_config.hpp"
#include "probeless/publish.hpp"
#include "probeless/source_registry.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <fstream>

namespace probeless::service {
namespace {

std::unique_ptr<FrameSource> tiny_replay(const std::filesystem::path& dir) {
  SourceSpec spec;
  spec.path = dir.string();
  spec.max_rate = true;
  return make_source(spec, "", {});
}

TEST(RecordingSource, RecordsEveryFrameItPassesOn) {
  test::TempDir tmp;
  test::write_tiny_recording(tmp.path() / "in", 6);
  std::vector<Frame> passed;
  std::vector<std::string> messages;
  {
    RecordingSource source(tiny_replay(tmp.path() / "in"), tmp.path() / "out", kRecordModeOptions,
                           [&](SourceLogLevel, const std::string& m) { messages.push_back(m); });
    while (auto f = source.next()) passed.push_back(*f);
    source.flush();
    EXPECT_EQ(source.recorded(), 6u);
    EXPECT_EQ(source.stats().errors, 0u);
  }
  ASSERT_EQ(messages.size(), 1u);
  EXPECT_EQ(messages[0],
            "record " + (tmp.path() / "out").string() +
                ": 6 frames recorded, 0 not recorded (0 left out because the disk did not keep up)");
  const RecordingReader out(tmp.path() / "out");
  ASSERT_EQ(out.size(), passed.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Frame f = out.load(i);
    EXPECT_EQ(f.t, passed[i].t);
    EXPECT_EQ(f.index, passed[i].index);
    EXPECT_EQ(cv::norm(f.left, passed[i].left, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(f.right, passed[i].right, cv::NORM_INF), 0);
  }
}

// The estimates of frames as they pass through record mode, and of the same
// frames replayed from the recording it made, are the same JSON.
TEST(RecordingSource, ReplayingARecordingReproducesTheLiveEstimates) {
  PROBELESS_REQUIRE_DEMO(demo);
  test::TempDir tmp;
  std::vector<std::string> live, replayed;
  {
    RecordingSource source(tiny_replay(demo), tmp.path() / "rec", kRecordModeOptions, {});
    Pipeline pipeline(source.rig(), preset_config("fast"));
    while (auto f = source.next())
      live.push_back(
          illumination_to_json(pipeline.process(*f).illumination, publish::VectorFrame::Enu).dump());
    source.flush();
  }
  std::unique_ptr<FrameSource> again = tiny_replay(tmp.path() / "rec");
  Pipeline pipeline(again->rig(), preset_config("fast"));
  while (auto f = again->next())
    replayed.push_back(
        illumination_to_json(pipeline.process(*f).illumination, publish::VectorFrame::Enu).dump());
  ASSERT_FALSE(live.empty());
  ASSERT_EQ(replayed.size(), live.size());
  for (std::size_t i = 0; i < live.size(); ++i) EXPECT_EQ(replayed[i], live[i]) << "frame " << i;
}

TEST(RecordingSource, AnUnwritableDirectoryCostsRecordingNotFrames) {
  test::TempDir tmp;
  test::write_tiny_recording(tmp.path() / "in", 5);
  std::ofstream(tmp.path() / "file") << "x";  // a directory cannot be made under a file
  std::vector<std::string> errors;
  RecordingSource source(tiny_replay(tmp.path() / "in"), tmp.path() / "file" / "out", kRecordModeOptions,
                         [&](SourceLogLevel level, const std::string& m) {
                           if (level == SourceLogLevel::Error) errors.push_back(m);
                         });
  int frames = 0;
  while (source.next()) ++frames;
  source.flush();
  EXPECT_EQ(frames, 5);
  EXPECT_EQ(source.recorded(), 0u);
  EXPECT_EQ(source.stats().errors, 5u);  // STATUS source_errors
  ASSERT_EQ(errors.size(), 1u);          // the same error is logged once
  EXPECT_NE(errors[0].find("cannot create the directory"), std::string::npos) << errors[0];
}

// A queue of one frame and a writer that syncs every frame, fed as fast as a
// replay reads: the frames the queue leaves out are counted, said in the log
// with their count, and add up with the recorded ones to every frame passed on.
TEST(RecordingSource, FramesTheDiskCannotTakeAreCountedAndLogged) {
  test::TempDir tmp;
  test::write_tiny_recording(tmp.path() / "in", 200, 10);
  std::vector<std::string> warnings;
  std::uint64_t recorded = 0, not_recorded = 0;
  int frames = 0;
  {
    RecordingSource source(
        tiny_replay(tmp.path() / "in"), tmp.path() / "out", RecordingWriteOptions{true, 0, 1},
        [&](SourceLogLevel level, const std::string& m) {
          if (level == SourceLogLevel::Warning) warnings.push_back(m);
        },
        1);
    while (source.next()) ++frames;
    source.flush();
    recorded = source.recorded();
    not_recorded = source.not_recorded();
    EXPECT_EQ(source.stats().errors, not_recorded);  // STATUS source_errors
  }
  EXPECT_EQ(frames, 200);
  EXPECT_EQ(recorded + not_recorded, 200u);
  EXPECT_EQ(RecordingReader(tmp.path() / "out").size(), recorded);
  if (not_recorded == 0) GTEST_SKIP() << "the disk kept up with every frame this time";
  ASSERT_GE(warnings.size(), 2u);
  EXPECT_NE(warnings.front().find(": the disk does not keep up: "), std::string::npos) << warnings.front();
  EXPECT_NE(warnings.front().find(" frames left out so far (STATUS source_errors)"), std::string::npos);
  EXPECT_NE(
      warnings.back().find(": " + std::to_string(recorded) + " frames recorded, " +
                           std::to_string(not_recorded) + " not recorded (" + std::to_string(not_recorded) +
                           " left out because the disk did not keep up)"),
      std::string::npos)
      << warnings.back();
}

}  // namespace
}  // namespace probeless::service
