#include "cli/pipeline_options.hpp"

#include "probeless/error.hpp"

namespace probeless::cli {

void PipelineOptions::add_to(CLI::App& cmd) {
  cmd.add_option(
         "--preset", preset,
         "speed/accuracy preset: fast, balanced, accurate (with --config it replaces the file's preset; "
         "the knobs the file sets still apply)")
      ->check(CLI::IsMember(preset_names()));
  cmd.add_option("--config", config_file, "a probelessd TOML config whose [pipeline] tables to use")
      ->check(CLI::ExistingFile);
  cmd.add_option("--threads", threads,
                 "frames in flight on this many cores (1 = one frame at a time; the results are the same)")
      ->check(CLI::Range(1, 64));
}

namespace {

// The file's tables with [pipeline] preset set to `name`: a knob set on its
// own in the file wins over the preset, whichever way the preset was chosen
// (docs/presets.md). A [pipeline] that is no table is left for the parser to
// refuse with its line.
void replace_preset(toml::table& root, const std::string& name) {
  if (toml::table* pipeline = root["pipeline"].as_table())
    pipeline->insert_or_assign("preset", name);
  else if (!root.contains("pipeline"))
    root.insert("pipeline", toml::table{{"preset", name}});
}

}  // namespace

PipelineConfig PipelineOptions::resolve() const {
  PipelineConfig c = preset_config(preset.empty() ? "balanced" : preset);
  if (!config_file.empty()) {
    try {
      toml::table root = toml::parse_file(config_file);
      if (!preset.empty()) replace_preset(root, preset);
      c = parse_pipeline_config(root, config_file);
    } catch (const toml::parse_error& e) {
      throw InputError(config_file, static_cast<int>(e.source().begin.line), std::string(e.description()));
    }
  }
  if (threads > 0) c.threads = threads;
  return c;
}

}  // namespace probeless::cli
