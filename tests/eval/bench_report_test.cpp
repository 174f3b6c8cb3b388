// The summary over recordings, its Markdown table and the CSV of `probeless bench`.
#include "probeless/bench.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

using namespace probeless;

namespace {

BenchRow row(const std::string& preset, const std::string& recording, double fps, double p99, double err) {
  BenchRow r;
  r.preset = preset;
  r.recording = recording;
  r.threads = 2;
  r.whole.frames = 12;
  r.whole.throughput_fps = fps;
  r.whole.ms_per_frame = 1000 / fps;
  r.whole.latency_p50_ms = 0.5 * p99;
  r.whole.latency_p99_ms = p99;
  r.whole.cpu_ms_per_frame = 1500 / fps;
  r.bare_disparity_ms = 10;
  r.bare_disparity_cpu_ms = 12;
  r.whole.throughput_ratio = 10 / r.whole.ms_per_frame;
  // The steady state: faster than the whole run, which the start-up slows.
  r.startup_ms = 2000 + fps;
  r.startup_frame = 0;
  r.steady.frames = 10;
  r.steady.throughput_fps = 1.5 * fps;
  r.steady.ms_per_frame = 1000 / r.steady.throughput_fps;
  r.steady.latency_p50_ms = 0.25 * p99;
  r.steady.latency_p99_ms = 0.5 * p99;
  r.steady.cpu_ms_per_frame = 1000 / fps;
  r.steady.throughput_ratio = 10 / r.steady.ms_per_frame;
  r.peak_rss_mb = 100 + fps;
  r.stage_ms = {{"disparity", 9}, {"shadow", 3}, {"total", 1500 / fps}};
  if (std::isfinite(err)) r.accuracy = {{"ratio_rel_err_rgb", {err, err, err}}};
  return r;
}

}  // namespace

TEST(BenchSummary, MediansOverRecordingsAndTheWorstLatencyAndMemory) {
  const std::vector<BenchRow> rows = {row("fast", "a", 60, 30, 0.08), row("fast", "b", 40, 50, 0.10),
                                      row("fast", "c", 50, 40, NAN), row("accurate", "a", 10, 200, 0.05)};
  const auto s = summarise(rows);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].preset, "fast");  // in the order the rows first name them
  EXPECT_EQ(s[0].recordings, 3u);
  EXPECT_DOUBLE_EQ(s[0].whole.throughput_fps, 50);
  EXPECT_DOUBLE_EQ(s[0].whole.min_throughput_fps, 40);
  EXPECT_DOUBLE_EQ(s[0].whole.latency_p99_ms, 50);
  EXPECT_DOUBLE_EQ(s[0].peak_rss_mb, 160);
  EXPECT_NEAR(s[0].ratio_error, 0.09, 1e-12);  // the recording without truth does not count
  EXPECT_DOUBLE_EQ(s[0].stage_ms.at("disparity"), 9);
  EXPECT_DOUBLE_EQ(s[0].whole.cpu_beyond_disparity_ms, 1500.0 / 50 - 12);  // the median recording's
  EXPECT_DOUBLE_EQ(s[0].startup_ms, 2050);                                 // median
  EXPECT_DOUBLE_EQ(s[0].max_startup_ms, 2060);                             // worst
  EXPECT_DOUBLE_EQ(s[0].steady.throughput_fps, 75);
  EXPECT_DOUBLE_EQ(s[0].steady.min_throughput_fps, 60);
  EXPECT_DOUBLE_EQ(s[0].steady.latency_p99_ms, 25);  // the worst recording's
  EXPECT_DOUBLE_EQ(s[0].steady.cpu_beyond_disparity_ms, 1000.0 / 50 - 12);
  EXPECT_NEAR(s[1].steady.throughput_ratio, 0.15, 1e-12);
  EXPECT_EQ(s[1].preset, "accurate");
  EXPECT_NEAR(s[1].whole.throughput_ratio, 0.1, 1e-12);  // 10 ms bare against 100 ms per frame
}

TEST(BenchSummary, RatioErrorNeedsTruth) {
  EXPECT_TRUE(std::isnan(ratio_error_of(row("fast", "a", 60, 30, NAN))));
  EXPECT_NEAR(ratio_error_of(row("fast", "a", 60, 30, 0.2)), 0.2, 1e-12);
}

TEST(BenchMarkdown, OneColumnPerPresetWithItsFigures) {
  const auto md =
      bench_markdown(summarise({row("fast", "a", 61.04, 30, 0.08), row("accurate", "a", 10, 200, 0.05)}));
  std::istringstream lines(md);
  std::string header, rule, first;
  std::getline(lines, header);
  std::getline(lines, rule);
  std::getline(lines, first);
  EXPECT_EQ(header, "| | fast | accurate |");
  EXPECT_EQ(rule, "|---|---|---|");
  EXPECT_NE(first.find("start-up ms"), std::string::npos) << first;
  EXPECT_NE(first.find("| 2061 (2061) | 2010 (2010) |"), std::string::npos) << first;
  EXPECT_NE(md.find("| steady state: throughput fps (slowest recording) | 91.6 (91.6) | 15.0 (15.0) |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| whole run: throughput fps (slowest recording) | 61.0 (61.0) | 10.0 (10.0) |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| steady state: CPU ms per frame beyond the bare disparity's | 4.4 | 88.0 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| k error, mean RGB | 8.0 % | 5.0 % |"), std::string::npos) << md;
  EXPECT_NE(md.find("| whole run: CPU ms per frame beyond the bare disparity's | 12.6 | 138.0 |"),
            std::string::npos)
      << md;
}

TEST(BenchCsv, AHeaderAndOneLinePerRow) {
  const std::string csv = bench_csv({row("fast", "a", 60, 30, 0.08), row("balanced", "b", 25, 80, NAN)});
  std::istringstream lines(csv);
  std::string header, line;
  std::getline(lines, header);
  EXPECT_EQ(header.rfind("preset,recording,threads,frames,throughput_fps,", 0), 0u) << header;
  int n = 0;
  while (std::getline(lines, line)) ++n;
  EXPECT_EQ(n, 2);
  EXPECT_NE(csv.find("\nfast,a,2,12,60,"), std::string::npos) << csv;
  EXPECT_NE(header.find(",startup_ms,startup_frame,steady_frames,steady_throughput_fps,"), std::string::npos)
      << header;
  EXPECT_NE(csv.find(",2060,0,10,90,"), std::string::npos) << csv;  // fast's start-up and steady state
}

TEST(BenchCsv, EveryLineHasTheHeadersColumns) {
  const std::string csv = bench_csv({row("fast", "a", 60, 30, 0.08), row("balanced", "b", 25, 80, NAN)});
  std::istringstream lines(csv);
  std::string line;
  std::vector<long> commas;
  while (std::getline(lines, line)) commas.push_back(std::count(line.begin(), line.end(), ','));
  ASSERT_EQ(commas.size(), 3u);
  EXPECT_EQ(commas[1], commas[0]);
  EXPECT_EQ(commas[2], commas[0]);
}

TEST(BenchRowJson, TheWholeRunAndTheSteadyStateUnderTheCsvsNames) {
  const nlohmann::json j = bench_row_json(row("fast", "a", 60, 30, 0.08));
  EXPECT_EQ(j["frames"], 12);
  EXPECT_DOUBLE_EQ(j["throughput_fps"].get<double>(), 60);
  EXPECT_DOUBLE_EQ(j["latency_p99_ms"].get<double>(), 30);
  EXPECT_EQ(j["steady_frames"], 10);
  EXPECT_DOUBLE_EQ(j["steady_throughput_fps"].get<double>(), 90);
  EXPECT_DOUBLE_EQ(j["steady_latency_p99_ms"].get<double>(), 15);
  EXPECT_DOUBLE_EQ(j["startup_ms"].get<double>(), 2060);
  // Every CSV column but the stages' and the accuracy's is a key of the JSON.
  std::istringstream header(bench_csv({}));
  std::string name;
  while (std::getline(header, name, ',')) {
    if (!name.empty() && name.back() == '\n') name.pop_back();
    if (name.rfind("stage_", 0) == 0 || name == "disparity_bad2_pct") break;
    EXPECT_TRUE(j.contains(name)) << name;
  }
}
