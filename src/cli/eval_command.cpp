// probeless eval DIR... [--json | --table]: the pipeline over recordings with
// truth, scored; with several recordings, a summary over them.
#include "cli/commands.hpp"
#include "cli/pipeline_options.hpp"
#include "cli/progress.hpp"
#include "probeless/eval.hpp"

#include <iostream>
#include <optional>

namespace probeless::cli {
namespace {

struct EvalArgs {
  std::vector<std::string> dirs;
  bool json = false;
  bool table = false;
  PipelineOptions pipeline;
};

nlohmann::json evaluate_one(const std::string& dir, const PipelineConfig& config) {
  EvalOptions options;
  options.pipeline = config;
  std::optional<ProgressBar> progress;
  options.progress = [&](std::size_t done, std::size_t total) {
    if (!progress) progress.emplace("eval " + dir, total);
    progress->update(done);
  };
  nlohmann::json result = evaluate_recording(dir, options);
  if (progress) progress->finish();
  return result;
}

// --json: a line per recording, then (several recordings) the summary last.
// --table: the Markdown table. Neither: the objects indented.
int run(const EvalArgs& args) {
  const PipelineConfig config = args.pipeline.resolve();
  std::vector<nlohmann::json> results;
  for (const std::string& dir : args.dirs) {
    results.push_back(evaluate_one(dir, config));
    if (args.json) std::cout << results.back().dump() << "\n" << std::flush;
    if (!args.json && !args.table) std::cout << results.back().dump(2) << "\n";
  }
  const bool several = results.size() > 1;
  const nlohmann::json summary = summarize_evaluations(results);
  if (args.table) std::cout << evaluation_table_markdown(results, summary);
  if (several && args.json) std::cout << summary.dump() << "\n";
  if (several && !args.json && !args.table) std::cout << summary.dump(2) << "\n";
  return 0;
}

const Registration reg{
    "eval", [](CLI::App& app) {
      auto args = std::make_shared<EvalArgs>();
      auto* cmd = app.add_subcommand("eval", "score the pipeline against recordings' truth");
      cmd->add_option("dirs", args->dirs, "recording directories with truth.json")
          ->required()
          ->check(CLI::ExistingDirectory);
      cmd->add_flag("--json", args->json,
                    "one JSON line per recording; with several, the summary (median and worst per key) last");
      cmd->add_flag("--table", args->table, "a Markdown table: a row per key, a column per recording");
      args->pipeline.add_to(*cmd);
      cmd->callback([args] { run_command("eval", [args] { return run(*args); }); });
    }};

}  // namespace
}  // namespace probeless::cli
