// Subcommand registration for the `probeless` tool. Each *_command.cpp defines
// a registrar at namespace scope:
//
//   static const probeless::cli::Registration reg{"sun", [](CLI::App& app) {...}};
//
// The callback adds its subcommand to `app` and sets its callback. Commands run
// through `run_command`, which turns exceptions into a message and an exit code
// (exit_codes.hpp: 66 for a missing or malformed input file, 1 otherwise; main
// returns 64 for usage errors), so no command crashes on bad input.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace probeless::cli {

using Registrar = std::function<void(CLI::App&)>;

struct Registration {
  Registration(std::string name, Registrar add);
};

// All registrations, sorted by name (so --help lists commands alphabetically).
std::vector<std::pair<std::string, Registrar>>& registry();

// Set by a subcommand's callback; main() returns it.
int& exit_code();

// Runs body; an exception becomes "probeless NAME: message" on stderr and exit code 1.
void run_command(const std::string& name, const std::function<int()>& body);

}  // namespace probeless::cli
