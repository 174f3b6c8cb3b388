// probelessd's configuration file (TOML; every key is documented in
// config/probeless.toml). Sections: [service], [source], [site], [http], [log], and the
// pipeline's [pipeline] tables (parsed by parse_pipeline_config). Unknown
// sections and keys are errors, so typos do not pass silently; every error is
// an InputError naming the file, the line and the key.
#pragma once

#include "probeless/error.hpp"
#include "probeless/publish.hpp"
#include "probeless/site.hpp"
#include "probeless/source_registry.hpp"

#include <toml++/toml.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <variant>

namespace probeless {

inline constexpr const char* kDefaultSocketPath = "/run/probeless/probeless.sock";

struct ServiceSection {
  std::string socket = kDefaultSocketPath;  // unix socket path; "" = none
  unsigned socket_mode = 0660;              // TOML: a string of octal digits, "0660"
  std::string tcp_address = "127.0.0.1";    // the TCP bind address
  std::uint16_t tcp_port = 0;               // 0 = no TCP listener
  std::size_t frame_queue = 4;              // frames waiting for the pipeline
  std::size_t report_queue = 16;            // reports waiting for the publisher
  publish::ServerLimits limits;             // max_clients, client_queue, client_max_dropped, max_line_bytes
};

// The source itself (kind, replay keys, [source.<kind>]) is the registry's
// SourceSpec (source_registry.hpp).
struct SourceSection : SourceSpec {
  std::size_t wait_for_clients = 0;  // start the source once this many clients watch
};

// Kept as given (a number in degrees or a string such as "48d12'29.5\"N") and
// passed on to the site parser (site.hpp).
using SiteValue = std::variant<double, std::string>;
// The value as the site parser reads it (a number printed with 12 digits).
std::string site_text(const SiteValue& value);
struct SiteSection {
  std::optional<SiteValue> latitude;  // as written: a number or a position string
  std::optional<SiteValue> longitude;
  std::optional<LatLon> position;  // parsed from both when the file is loaded
  std::optional<double> height_m;
  std::optional<double> magnetic_declination_deg;
};

// The browser client's installed directory (DATADIR/probeless/web of the
// install prefix). Defined in service_config.cpp, the one file that is compiled
// with the prefix, so that installing to another prefix rebuilds one file.
std::string default_web_root();

struct HttpSection {
  bool enabled = false;
  std::string host = "127.0.0.1";  // TOML: bind = "HOST:PORT"
  std::uint16_t port = 8080;
  std::string web_root = default_web_root();
  std::size_t max_clients = 64;
};

struct LogSection {
  std::string level = "info";  // trace | debug | info | warning | error | critical
};

struct ServiceConfig {
  std::string file;  // "" = built-in defaults
  ServiceSection service;
  SourceSection source;
  SiteSection site;
  HttpSection http;
  LogSection log;
  toml::table root;  // the whole document, for parse_pipeline_config
};

// Validates every section except [pipeline] (whose keys belong to the pipeline).
ServiceConfig parse_service_config(const toml::table& root, const std::string& file);
// Reads and parses a file; TOML syntax errors become InputErrors with the line.
ServiceConfig load_service_config(const std::filesystem::path& file);

// The HTTP endpoint's options from [http] (and [service] max_line_bytes for its
// WebSocket messages); none when it is not enabled.
std::optional<publish::HttpOptions> http_options(const ServiceConfig& config);

// What differs between two configs in keys that only a restart applies
// (sockets, queues, source): "[service] socket, [source] path", or "".
std::string restart_only_changes(const ServiceConfig& before, const ServiceConfig& after);

}  // namespace probeless
