// probeless: the command-line tools (replay, eval, synth, sun, bench, ...).
#include "cli/commands.hpp"
#include "probeless/exit_codes.hpp"
#include "probeless/pipeline.hpp"

#include <algorithm>

int main(int argc, char** argv) {
  probeless::bound_heap_growth();
  CLI::App app{"probeless: outdoor illumination from a stereo camera, without a light probe"};
  app.set_version_flag("--version", std::string("probeless ") + PROBELESS_VERSION);
  app.require_subcommand(1);
  auto& reg = probeless::cli::registry();
  std::sort(reg.begin(), reg.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [name, add] : reg) add(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? probeless::kExitOk : probeless::kExitUsage;  // --help, --version: 0
  }
  return probeless::cli::exit_code();
}
