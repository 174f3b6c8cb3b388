// Options shared by the commands that run the pipeline (replay, eval, bench):
// --preset NAME, --config FILE (the [pipeline] tables of a probelessd config)
// and --threads N.
#pragma once

#include "probeless/pipeline_config.hpp"

#include <CLI/CLI.hpp>

#include <string>

namespace probeless::cli {

struct PipelineOptions {
  std::string preset;
  std::string config_file;
  int threads = 0;  // --threads; 0 keeps the config's

  void add_to(CLI::App& cmd);
  // The config: --preset (balanced when not given), replacing the file's
  // [pipeline] preset when a file is given; then the knobs the file sets on
  // their own, which win over either preset; then --threads. Throws
  // InputError for a bad file.
  PipelineConfig resolve() const;
};

}  // namespace probeless::cli
