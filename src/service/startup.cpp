#include "startup.hpp"

#include "journal_log.hpp"
#include "probeless/source_registry.hpp"
#include "processor.hpp"

#include <netdb.h>
#include <sys/socket.h>
#include <sys/un.h>

namespace probeless::service {
namespace {

[[noreturn]] void config_error(const ServiceConfig& config, const std::string& what) {
  throw StartupError(kExitConfig,
                     (config.file.empty() ? std::string("(defaults)") : config.file) + ": " + what);
}

void check_unix_socket(const ServiceConfig& config) {
  const std::string& path = config.service.socket;
  if (path.size() > max_unix_socket_path())
    config_error(config, "[service] socket: the path is " + std::to_string(path.size()) +
                             " bytes; a unix socket path has at most " +
                             std::to_string(max_unix_socket_path()));
}

// A name or address getaddrinfo(3) cannot turn into an address now will not
// bind at start either.
void check_tcp_address(const ServiceConfig& config) {
  if (config.service.tcp_port == 0) return;
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  const int rc = ::getaddrinfo(config.service.tcp_address.c_str(), nullptr, &hints, &found);
  if (found) ::freeaddrinfo(found);
  if (rc != 0)
    config_error(config,
                 "[service] tcp_address \"" + config.service.tcp_address + "\": " + ::gai_strerror(rc));
}

}  // namespace

std::size_t max_unix_socket_path() { return sizeof(sockaddr_un::sun_path) - 1; }

void check_settings(const ServiceConfig& config) {
  if (!parse_log_level(config.log.level))
    config_error(config, "[log] level: unknown level " + config.log.level);
  check_unix_socket(config);
  check_tcp_address(config);
  try {
    check_pipeline_config(config);
  } catch (const std::exception& e) {
    throw StartupError(kExitConfig, e.what());
  }
}

OpenedSource open_source(const ServiceConfig& config, SourceLogFn log) {
  try {
    std::unique_ptr<FrameSource> source = make_source(config.source, config.file, std::move(log));
    FrameSource* raw = source.get();
    return {std::move(source), [raw] { raw->stop(); }, [raw] { return raw->stats().errors; }};
  } catch (const std::invalid_argument& e) {
    config_error(config, e.what());
  } catch (const std::exception& e) {
    throw StartupError(kExitNoInput, e.what());
  }
}

void check_startup(const ServiceConfig& config) {
  check_settings(config);
  (void)open_source(config, {});
}

}  // namespace probeless::service
