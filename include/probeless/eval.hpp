// `probeless eval`: the pipeline over a recording with truth, scored.
#pragma once

#include "probeless/pipeline.hpp"
#include "probeless/pipeline_config.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <string>

namespace probeless {

struct EvalOptions {
  PipelineConfig pipeline;
  // Geometry is scored on every `geometry_every`-th frame (it is costly to
  // score, not to compute); V_sky on the last frame (the cache's static scene).
  int geometry_every = 1;
  std::function<void(std::size_t done, std::size_t total)> progress;
  // Called with every frame's report (e.g. to collect per-stage timings).
  std::function<void(const FrameReport&)> on_report;
};

// Runs the pipeline over every frame of `dir` and returns one JSON object with
// the keys of docs/eval.md. Keys whose truth is missing are null. Throws
// InputError for a recording without truth.json.
nlohmann::json evaluate_recording(const std::filesystem::path& dir, const EvalOptions& options);

}  // namespace probeless
