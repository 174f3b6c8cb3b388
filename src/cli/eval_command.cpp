// probeless eval DIR [--json]: the pipeline over a recording with truth, scored.
#include "cli/commands.hpp"
#include "cli/pipeline_options.hpp"
#include "cli/progress.hpp"
#include "probeless/eval.hpp"

#include <iostream>
#include <optional>

namespace probeless::cli {
namespace {

struct EvalArgs {
  std::string dir;
  bool json = false;
  PipelineOptions pipeline;
};

int run(const EvalArgs& args) {
  EvalOptions options;
  options.pipeline = args.pipeline.resolve();
  std::optional<ProgressBar> progress;
  options.progress = [&](std::size_t done, std::size_t total) {
    if (!progress) progress.emplace("eval", total);
    progress->update(done);
  };
  const nlohmann::json result = evaluate_recording(args.dir, options);
  if (progress) progress->finish();
  if (args.json)
    std::cout << result.dump() << "\n";
  else
    std::cout << result.dump(2) << "\n";
  return 0;
}

const Registration reg{
    "eval", [](CLI::App& app) {
      auto args = std::make_shared<EvalArgs>();
      auto* cmd = app.add_subcommand("eval", "score the pipeline against a recording's truth");
      cmd->add_option("dir", args->dir, "recording directory with truth.json")
          ->required()
          ->check(CLI::ExistingDirectory);
      cmd->add_flag("--json", args->json, "print the result as one JSON line (the last line of stdout)");
      args->pipeline.add_to(*cmd);
      cmd->callback([args] { run_command("eval", [args] { return run(*args); }); });
    }};

}  // namespace
}  // namespace probeless::cli
