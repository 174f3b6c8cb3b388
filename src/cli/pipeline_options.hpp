// Options shared by the commands that run the pipeline (replay, eval, bench):
// --preset NAME and --config FILE (the [pipeline] tables of a probelessd config).
#pragma once

#include "probeless/pipeline_config.hpp"

#include <CLI/CLI.hpp>

#include <string>

namespace probeless::cli {

struct PipelineOptions {
  std::string preset;
  std::string config_file;

  void add_to(CLI::App& cmd);
  // The config: the file's [pipeline] tables when given, then --preset (which
  // replaces the file's preset and its knobs). Throws InputError for a bad file.
  PipelineConfig resolve() const;
};

}  // namespace probeless::cli
