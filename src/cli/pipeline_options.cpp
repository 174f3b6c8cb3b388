#include "cli/pipeline_options.hpp"

#include "probeless/error.hpp"

namespace probeless::cli {

void PipelineOptions::add_to(CLI::App& cmd) {
  cmd.add_option("--preset", preset, "speed/accuracy preset: fast, balanced, accurate")
      ->check(CLI::IsMember(preset_names()));
  cmd.add_option("--config", config_file, "a probelessd TOML config whose [pipeline] tables to use")
      ->check(CLI::ExistingFile);
  cmd.add_option("--threads", threads,
                 "frames in flight on this many cores (1 = one frame at a time; the results are the same)")
      ->check(CLI::Range(1, 64));
}

PipelineConfig PipelineOptions::resolve() const {
  PipelineConfig c = preset_config("balanced");
  if (!config_file.empty()) {
    try {
      c = parse_pipeline_config(toml::parse_file(config_file), config_file);
    } catch (const toml::parse_error& e) {
      throw InputError(config_file, static_cast<int>(e.source().begin.line), std::string(e.description()));
    }
  }
  if (!preset.empty()) c = preset_config(preset);
  if (threads > 0) c.threads = threads;
  return c;
}

}  // namespace probeless::cli
