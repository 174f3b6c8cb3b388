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
  {
    RecordingSource source(tiny_replay(tmp.path() / "in"), tmp.path() / "out", kRecordModeOptions, {});
    while (auto f = source.next()) passed.push_back(*f);
    source.flush();
    EXPECT_EQ(source.recorded(), 6u);
    EXPECT_EQ(source.stats().errors, 0u);
  }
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

}  // namespace
}  // namespace probeless::service
