// What probelessd builds before it serves, as one path shared by the start and
// --check-config, so a config that passes the check also starts: the log
// level, the site, the sockets' addresses, the pipeline and the source. Each
// failure carries the exit code a supervisor acts on (exit_codes.hpp).
#pragma once

#include "probeless/exit_codes.hpp"
#include "probeless/frame_source.hpp"
#include "probeless/service_config.hpp"

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

namespace probeless::service {

class StartupError : public std::runtime_error {
 public:
  StartupError(ExitCode code, const std::string& what) : std::runtime_error(what), code_(code) {}
  ExitCode code() const { return code_; }

 private:
  ExitCode code_;
};

// Everything but the source: throws StartupError(kExitConfig) naming the file and key.
void check_settings(const ServiceConfig& config);

// The longest unix socket path the kernel takes (sockaddr_un::sun_path less its NUL).
std::size_t max_unix_socket_path();

struct OpenedSource {
  std::unique_ptr<FrameSource> source;
  std::function<void()> interrupt;        // wakes a blocked next() (stop)
  std::function<std::uint64_t()> errors;  // frames it could not deliver
};
// Opens the configured source through the registry (source_registry.hpp; for a
// replay: reads recording.json and the frame index, not the images). What the
// config lacks or gets wrong (a back end throws std::invalid_argument) is
// kExitConfig; a source that cannot be opened, kExitNoInput. A camera that is
// absent is not an error here: its back end keeps reconnecting.
OpenedSource open_source(const ServiceConfig& config, SourceLogFn log);

// --check-config: check_settings plus open_source, as start-up does them.
void check_startup(const ServiceConfig& config);

}  // namespace probeless::service
