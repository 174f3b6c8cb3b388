#include "probeless/service_config.hpp"

#include "probeless/client.hpp"
#include "probeless/config_table.hpp"
#include "probeless/site.hpp"

#include <spdlog/common.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#ifndef PROBELESS_DEFAULT_WEB_ROOT
#define PROBELESS_DEFAULT_WEB_ROOT "/usr/local/share/probeless/web"
#endif

namespace probeless {

std::string default_web_root() { return PROBELESS_DEFAULT_WEB_ROOT; }

std::string site_text(const SiteValue& v) {
  if (const double* d = std::get_if<double>(&v)) {
    std::ostringstream out;
    out.precision(12);
    out << *d;
    return out.str();
  }
  return std::get<std::string>(v);
}

namespace {

const toml::table* section(const toml::table& root, const std::string& name, const std::string& file) {
  const toml::node* n = root.get(name);
  if (!n) return nullptr;
  if (!n->is_table())
    throw InputError(file, static_cast<int>(n->source().begin.line),
                     name + ": expected a [" + name + "] table");
  return n->as_table();
}

std::size_t read_size(ConfigTable& t, const std::string& key, std::size_t value, std::int64_t min,
                      std::int64_t max) {
  std::int64_t v = static_cast<std::int64_t>(value);
  t.read(key, v, min, max);
  return static_cast<std::size_t>(v);
}

void parse_service(const toml::table* table, const std::string& file, ServiceSection& s) {
  ConfigTable t(table, "service", file);
  t.read("socket", s.socket);
  std::string mode;
  t.read("socket_mode", mode);
  if (!mode.empty()) {
    if (mode.size() > 4 || mode.find_first_not_of("01234567") != std::string::npos)
      t.fail("socket_mode", "expected octal digits such as \"0660\", got \"" + mode + "\"");
    s.socket_mode = static_cast<unsigned>(std::stoul(mode, nullptr, 8));
  }
  t.read("tcp_address", s.tcp_address);
  if (s.tcp_address.empty()) t.fail("tcp_address", "must not be empty (set tcp_port = 0 to disable TCP)");
  std::int64_t port = s.tcp_port;
  t.read("tcp_port", port, 0, 65535);
  s.tcp_port = static_cast<std::uint16_t>(port);
  s.frame_queue = read_size(t, "frame_queue", s.frame_queue, 1, 1024);
  s.report_queue = read_size(t, "report_queue", s.report_queue, 1, 4096);
  s.limits.max_clients = read_size(t, "max_clients", s.limits.max_clients, 1, 100000);
  s.limits.client_queue = read_size(t, "client_queue", s.limits.client_queue, 1, 100000);
  s.limits.client_max_dropped = read_size(t, "client_max_dropped", s.limits.client_max_dropped, 0, 100000000);
  s.limits.max_line_bytes = read_size(t, "max_line_bytes", s.limits.max_line_bytes, 64, 1 << 20);
  t.unknown_keys_are_errors();
}

void parse_source(const toml::table* table, const std::string& file, SourceSection& s) {
  ConfigTable t(table, "source", file);
  t.read("kind", s.kind);
  const int kind_line = table && table->get("kind")
                            ? static_cast<int>(table->get("kind")->source().begin.line)
                            : (table ? static_cast<int>(table->source().begin.line) : 0);
  // [source.<kind>] tables of other built-in kinds may stay in the file (switching kind is one edit).
  if (table)
    for (const auto& [key, node] : *table)
      if (node.is_table() && find_source_kind(std::string(key.str()))) t.read_table(std::string(key.str()));
  const toml::table* own = t.read_table(s.kind);
  if (own) s.options = *own;
  if (const toml::table* encoders = t.read_table("encoders")) {
    check_encoders(s.kind, *encoders, file);  // the parsed table itself, for its lines
    s.encoders = *encoders;
  }
  t.read("path", s.path);
  t.read("rate", s.rate, 1e-3, 1e3);
  t.read("max_rate", s.max_rate);
  t.read("loop", s.loop);
  s.wait_for_clients = read_size(t, "wait_for_clients", s.wait_for_clients, 0, 100000);
  t.unknown_keys_are_errors();
  static const toml::table none;
  check_source(s.kind, own ? *own : none, file, kind_line);  // the parsed table itself: it knows its lines
}

void parse_site(const toml::table* table, const std::string& file, SiteSection& s) {
  ConfigTable t(table, "site", file);
  s.latitude = t.read_number_or_string("latitude");
  s.longitude = t.read_number_or_string("longitude");
  if (s.latitude && std::holds_alternative<double>(*s.latitude) &&
      std::abs(std::get<double>(*s.latitude)) > 90)
    t.fail("latitude", "must be from -90 to 90 degrees");
  if (s.longitude && std::holds_alternative<double>(*s.longitude) &&
      std::abs(std::get<double>(*s.longitude)) > 360)
    t.fail("longitude", "must be from -360 to 360 degrees");
  if (s.latitude.has_value() != s.longitude.has_value())
    t.fail(s.latitude ? "latitude" : "longitude", "latitude and longitude must be given together");
  if (s.latitude) {
    // Parsed once, here, so the error names the line.
    try {
      s.position = parse_latitude_longitude(site_text(*s.latitude), site_text(*s.longitude));
    } catch (const std::invalid_argument& e) {
      t.fail("latitude", e.what());
    }
  }
  s.height_m = t.read_optional("height_m", -1000, 100000);
  s.magnetic_declination_deg = t.read_optional("magnetic_declination_deg", -180, 180);
  t.unknown_keys_are_errors();
}

void parse_http(const toml::table* table, const std::string& file, HttpSection& s) {
  ConfigTable t(table, "http", file);
  t.read("enabled", s.enabled);
  std::string bind;
  t.read("bind", bind);
  if (!bind.empty()) {
    try {
      const publish::Endpoint e = publish::parse_tcp_endpoint(bind);
      s.host = e.tcp_host;
      s.port = e.tcp_port;
    } catch (const std::invalid_argument& e) {
      t.fail("bind", std::string("expected HOST:PORT such as \"127.0.0.1:8080\": ") + e.what());
    }
  }
  t.read("web_root", s.web_root);
  s.max_clients = read_size(t, "max_clients", s.max_clients, 1, 100000);
  t.unknown_keys_are_errors();
}

void parse_log(const toml::table* table, const std::string& file, LogSection& s) {
  ConfigTable t(table, "log", file);
  t.read("level", s.level);
  static const std::vector<std::string> levels = {"trace", "debug", "info", "warning", "error", "critical"};
  if (std::find(levels.begin(), levels.end(), s.level) == levels.end())
    t.fail("level", "expected trace, debug, info, warning, error or critical, got \"" + s.level + "\"");
  t.unknown_keys_are_errors();
}

}  // namespace

ServiceConfig parse_service_config(const toml::table& root, const std::string& file) {
  ServiceConfig c;
  c.file = file;
  for (const auto& [key, node] : root) {
    const std::string k(key.str());
    if (k != "service" && k != "source" && k != "site" && k != "http" && k != "log" && k != "pipeline")
      throw InputError(file, static_cast<int>(node.source().begin.line),
                       k + ": unknown section (service, source, site, http, log, pipeline)");
  }
  parse_service(section(root, "service", file), file, c.service);
  parse_source(section(root, "source", file), file, c.source);
  parse_site(section(root, "site", file), file, c.site);
  parse_http(section(root, "http", file), file, c.http);
  parse_log(section(root, "log", file), file, c.log);
  c.root = root;
  return c;
}

ServiceConfig load_service_config(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw InputError(name, 0, "no such config file");
  try {
    const toml::table root = toml::parse_file(name);
    return parse_service_config(root, name);
  } catch (const toml::parse_error& e) {
    throw InputError(name, static_cast<int>(e.source().begin.line), std::string(e.description()));
  }
}

std::optional<publish::HttpOptions> http_options(const ServiceConfig& c) {
  if (!c.http.enabled) return std::nullopt;
  publish::HttpOptions o;
  o.host = c.http.host;
  o.port = c.http.port;
  o.web_root = c.http.web_root;
  o.max_clients = c.http.max_clients;
  o.max_message_bytes = c.service.limits.max_line_bytes;
  return o;
}

std::string restart_only_changes(const ServiceConfig& a, const ServiceConfig& b) {
  std::vector<std::string> changed;
  auto check = [&](bool differs, const char* what) {
    if (differs) changed.emplace_back(what);
  };
  const auto& s = a.service;
  const auto& t = b.service;
  check(s.socket != t.socket, "[service] socket");
  check(s.socket_mode != t.socket_mode, "[service] socket_mode");
  check(s.tcp_address != t.tcp_address, "[service] tcp_address");
  check(s.tcp_port != t.tcp_port, "[service] tcp_port");
  check(s.frame_queue != t.frame_queue, "[service] frame_queue");
  check(s.report_queue != t.report_queue, "[service] report_queue");
  check(s.limits.max_line_bytes != t.limits.max_line_bytes,
        "[service] max_line_bytes (new connections only)");
  check(a.source.kind != b.source.kind, "[source] kind");
  check(a.source.path != b.source.path, "[source] path");
  check(a.source.rate != b.source.rate, "[source] rate");
  check(a.source.max_rate != b.source.max_rate, "[source] max_rate");
  check(a.source.loop != b.source.loop, "[source] loop");
  check(a.source.options != b.source.options, "[source.<kind>]");
  check(a.source.encoders != b.source.encoders, "[source.encoders]");
  check(a.source.wait_for_clients != b.source.wait_for_clients, "[source] wait_for_clients");
  check(a.site.latitude != b.site.latitude || a.site.longitude != b.site.longitude ||
            a.site.height_m != b.site.height_m ||
            a.site.magnetic_declination_deg != b.site.magnetic_declination_deg,
        "[site]");
  check(a.http.enabled != b.http.enabled || a.http.host != b.http.host || a.http.port != b.http.port ||
            a.http.web_root != b.http.web_root || a.http.max_clients != b.http.max_clients,
        "[http]");
  std::ostringstream out;
  for (std::size_t i = 0; i < changed.size(); ++i) out << (i ? ", " : "") << changed[i];
  return out.str();
}

}  // namespace probeless
