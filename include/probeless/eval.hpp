// `probeless eval`: the pipeline over a recording with truth, scored.
#pragma once

#include "probeless/pipeline.hpp"
#include "probeless/pipeline_config.hpp"
#include "probeless/pipeline_runner.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace probeless {

struct EvalOptions {
  PipelineConfig pipeline;
  // Geometry is scored on every `geometry_every`-th frame (it is costly to
  // score, not to compute); V_sky on the last frame (the cache's static scene).
  int geometry_every = 1;
  std::function<void(std::size_t done, std::size_t total)> progress;
  // Called with every frame's report and latency (e.g. to collect per-stage timings).
  std::function<void(const RunReport&)> on_report;
};

// Runs the pipeline over every frame of `dir` and returns one JSON object with
// the keys of docs/eval.md. Keys whose truth is missing are null. Throws
// InputError for a recording without truth.json.
nlohmann::json evaluate_recording(const std::filesystem::path& dir, const EvalOptions& options);

// The summary of several recordings' evaluate_recording objects:
// {"summary": {key: {"median", "worst", "worst_is", "recordings"}}, "recordings": [names]}.
// Per key the median and the worst value over the recordings that have it
// (null where none has); "worst" is the minimum for scores where higher is
// better (precision, recall, accuracy, coverage, density) and the maximum for
// errors; arrays (R/G/B) are summarised per channel.
nlohmann::json summarize_evaluations(const std::vector<nlohmann::json>& recordings);

// The same as a Markdown table: a row per key, a column per recording, then
// the median and the worst.
std::string evaluation_table_markdown(const std::vector<nlohmann::json>& recordings,
                                      const nlohmann::json& summary);

}  // namespace probeless
