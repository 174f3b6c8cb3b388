// The built `probeless` tool as a child process (stdout and stderr to a file).
#pragma once

#include "build_paths.hpp"
#include "service/daemon_process.hpp"

namespace probeless::test {

inline std::filesystem::path probeless_cli_path() {
  const char* env = std::getenv("PROBELESS_BINARY_DIR");
  return (env && *env ? std::filesystem::path(env) : probeless::test::binary_dir()) / "src" / "cli" /
         "probeless";
}

// Runs `probeless args...` to completion; the exit code and everything it printed.
inline std::pair<std::optional<int>, std::string> run_cli(const std::vector<std::string>& args,
                                                          const std::filesystem::path& log) {
  DaemonProcess p(args, log, probeless_cli_path());
  const auto code = p.wait_exit(std::chrono::seconds(60));
  return {code, p.log()};
}

}  // namespace probeless::test
