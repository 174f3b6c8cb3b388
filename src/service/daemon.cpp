// probelessd's main: options, config, source, processor, service, and the
// signal loop (SIGHUP reload, SIGTERM/SIGINT stop) on the main thread. Exit
// codes are exit_codes.hpp's; docs/service.md lists them.
#include "daemon.hpp"

#include "fd_limit.hpp"
#include "journal_log.hpp"
#include "probeless/client.hpp"
#include "processor.hpp"
#include "recording_source.hpp"
#include "socket_activation.hpp"
#include "startup.hpp"
#include "systemd_notify.hpp"

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <unistd.h>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <iostream>

namespace probeless::service {
namespace {

struct Overrides {
  std::string replay, socket, tcp, log_level, record;
  std::optional<double> rate;
  bool max_rate = false, loop = false;
  std::optional<std::size_t> wait_clients;
};

// Command-line options win over the file, on start and on every reload.
void apply(const Overrides& o, ServiceConfig& c) {
  if (!o.replay.empty()) c.source.replay_instead(o.replay);
  if (o.rate) c.source.rate = *o.rate;
  if (o.max_rate) c.source.max_rate = true;
  if (o.loop) c.source.loop = true;
  if (o.wait_clients) c.source.wait_for_clients = *o.wait_clients;
  if (!o.socket.empty()) c.service.socket = o.socket;
  if (!o.tcp.empty()) {
    const publish::Endpoint e = publish::parse_tcp_endpoint(o.tcp);
    c.service.tcp_address = e.tcp_host;
    c.service.tcp_port = e.tcp_port;
  }
  if (!o.log_level.empty()) c.log.level = o.log_level;
}

void log_source_message(SourceLogLevel level, const std::string& message) {
  spdlog::log(level == SourceLogLevel::Error     ? spdlog::level::err
              : level == SourceLogLevel::Warning ? spdlog::level::warn
                                                 : spdlog::level::info,
              "{}", message);
}

spdlog::level::level_enum level_of(const ServiceConfig& c) {
  return parse_log_level(c.log.level).value_or(spdlog::level::info);
}

// The config file (if any) with the command line applied, checked as start-up
// checks it; throws StartupError.
ServiceConfig load_checked(const std::string& file, const Overrides& overrides) {
  ServiceConfig config;
  try {
    if (!file.empty()) config = load_service_config(file);
    apply(overrides, config);
  } catch (const std::exception& e) {
    throw StartupError(kExitConfig, e.what());
  }
  check_settings(config);
  return config;
}

// --list-sources [--config FILE]: the file's [source.encoders] says which USB
// counter devices to look for.
int print_sources(const std::string& file) {
  try {
    ServiceConfig config;
    if (!file.empty()) config = load_service_config(file);
    std::cout << list_sources(config.source.encoders, config.file);
    return kExitOk;
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return kExitConfig;
  }
}

int check_config(const std::string& file, const Overrides& overrides) {
  try {
    check_startup(load_checked(file, overrides));
    std::cout << "ok\n";
    return kExitOk;
  } catch (const StartupError& e) {
    std::cerr << e.what() << "\n";
    return e.code();
  }
}

void reload(const Overrides& overrides, ServiceConfig& current, Service& service,
            const Processor& processor) {
  if (current.file.empty()) {
    spdlog::info("SIGHUP: no config file given, nothing to reload");
    return;
  }
  ServiceConfig next;
  try {
    next = load_checked(current.file, overrides);
  } catch (const std::exception& e) {
    spdlog::error("reload of {} failed, keeping the previous configuration: {}", current.file, e.what());
    return;
  }
  spdlog::default_logger()->set_level(level_of(next));
  service.set_limits(next.service.limits);
  const std::string restart = restart_only_changes(current, next);
  if (!restart.empty()) spdlog::warn("reload: restart probelessd to apply: {}", restart);
  service.run_between_frames([reconfigure = processor.reconfigure, next] {
    try {
      const std::string reset = reconfigure(next);
      if (!reset.empty()) spdlog::info("reload: the changed pipeline keys reset: {}", reset);
    } catch (const std::exception& e) {
      spdlog::error("reload: pipeline reconfiguration failed, keeping the previous knobs: {}", e.what());
    }
  });
  current = std::move(next);
  spdlog::info("reloaded {}", current.file);
}

// The socket's directory must exist and be writable; say how to fix it if not.
bool socket_dir_ok(const std::string& socket) {
  if (socket.empty()) return true;
  const std::filesystem::path dir = std::filesystem::path(socket).parent_path();
  const std::string d = dir.empty() ? "." : dir.string();
  if (::access(d.c_str(), W_OK) == 0) return true;
  spdlog::error(
      "cannot create the unix socket {}: directory {} is not writable ({}); run probelessd as the systemd "
      "service (RuntimeDirectory=probeless) or pass --socket PATH",
      socket, d, std::strerror(errno));
  return false;
}

// Each client holds a descriptor: more clients than RLIMIT_NOFILE leaves room
// for would starve the source of file handles.
publish::ServerLimits capped_by_descriptors(publish::ServerLimits limits) {
  const auto soft = descriptor_soft_limit();
  const auto allowed = clients_allowed_by(soft);
  if (allowed && limits.max_clients > *allowed) {
    spdlog::warn(
        "max_clients {} capped to {}: RLIMIT_NOFILE is {} and {} descriptors are kept for the source",
        limits.max_clients, *allowed, *soft, kReservedDescriptors);
    limits.max_clients = std::max<std::size_t>(*allowed, 1);
  }
  return limits;
}

// Where clients connect: the sockets the service manager passed, if any (the
// socket unit then owns the addresses), else the configured ones.
void set_listeners(publish::ServerOptions& server, const ServiceConfig& config, const Overrides& overrides,
                   const InheritedSockets& inherited) {
  if (!inherited.fds.empty()) {
    server.listen_fds = inherited.fds;
    return;
  }
  server.unix_path = config.service.socket;
  server.unix_mode = config.service.socket_mode;
  // --tcp HOST:0 asks for an ephemeral port (logged), which the file cannot express.
  if (config.service.tcp_port != 0 || !overrides.tcp.empty()) {
    server.tcp_host = config.service.tcp_address;
    server.tcp_port = config.service.tcp_port;
  }
}

ServiceOptions service_options(const ServiceConfig& config, const Overrides& overrides,
                               const OpenedSource& source, const InheritedSockets& inherited) {
  ServiceOptions options;
  set_listeners(options.server, config, overrides, inherited);
  options.server.limits = capped_by_descriptors(config.service.limits);
  options.server.log = [](const std::string& m) { spdlog::warn("{}", m); };
  options.frame_queue = config.service.frame_queue;
  options.report_queue = config.service.report_queue;
  options.lossless = config.source.max_rate;
  options.wait_for_clients = config.source.wait_for_clients;
  options.http = http_options(config);
  options.interrupt_source = source.interrupt;
  options.source_errors = source.errors;
  auto watchdog = std::make_shared<Watchdog>();
  options.heartbeat = [watchdog] { watchdog->kick(); };
  return options;
}

void log_serving(const ServiceOptions& options, const Service& service, const InheritedSockets& inherited,
                 const std::string& source, const std::string& processing) {
  std::string where = options.server.unix_path.empty() ? "" : "unix " + options.server.unix_path;
  if (!options.server.tcp_host.empty())
    where += std::string(where.empty() ? "" : " and ") + "tcp " + options.server.tcp_host + ":" +
             std::to_string(service.tcp_port());
  if (!inherited.fds.empty()) where = describe(inherited);
  spdlog::info("probelessd {} (protocol {}.{}) serving {}; source {}; processing: {}", PROBELESS_VERSION,
               publish::kProtoMajor, publish::kProtoMinor, where, source, processing);
}

// The sockets of socket activation; nullopt (after logging why) when they are
// unusable.
std::optional<InheritedSockets> inherited_sockets() {
  try {
    InheritedSockets sockets = take_inherited_sockets();
    if (!sockets.fds.empty())
      spdlog::info("{}: the configured socket and TCP address are not used", describe(sockets));
    return sockets;
  } catch (const std::invalid_argument& e) {
    spdlog::error("{}", e.what());
    return std::nullopt;
  }
}

// A source that ended: a replay that finished is success; one that delivered
// nothing, or a loop that stopped (a pass without a readable frame), is not.
int finished_exit_code(const Service& service, const ServiceConfig& config) {
  const std::string error = service.source_error();
  if (!error.empty()) {
    spdlog::error("the source failed: {}", error);
    return kExitIoError;
  }
  const publish::StatusInfo status = service.status();
  if (status.frames_captured == 0) {
    spdlog::error("the source delivered no usable frame ({} could not be read)", status.source_errors);
    return kExitNoInput;
  }
  if (config.source.loop) {
    spdlog::error("the looping replay stopped: a whole pass had no readable frame");
    return kExitIoError;
  }
  return kExitOk;
}

int signal_loop(const sigset_t& signals, const Overrides& overrides, ServiceConfig& config, Service& service,
                const Processor& processor) {
  auto last_status = std::chrono::steady_clock::now();
  for (;;) {
    const timespec wait{0, 100'000'000};
    const int sig = sigtimedwait(&signals, nullptr, &wait);
    if (sig == SIGTERM || sig == SIGINT) {
      spdlog::info("{}: stopping", sig == SIGTERM ? "SIGTERM" : "SIGINT");
      notify_stopping();
      service.stop();
      return kExitOk;
    }
    if (sig == SIGHUP) reload(overrides, config, service, processor);
    if (service.finished()) {
      notify_stopping();
      service.stop();
      return finished_exit_code(service, config);
    }
    if (std::chrono::steady_clock::now() - last_status >= std::chrono::seconds(1)) {
      last_status = std::chrono::steady_clock::now();
      notify_status(status_line(service.status()));
    }
  }
}

int serve(const Overrides& overrides, ServiceConfig config, bool estimate) {
  const std::optional<InheritedSockets> inherited = inherited_sockets();
  if (!inherited) return kExitConfig;
  if (inherited->fds.empty() && overrides.socket.empty() && !socket_dir_ok(config.service.socket))
    return kExitCantCreate;

  // Signals are taken synchronously by the main thread (sigtimedwait); every
  // thread started from here on inherits the mask.
  sigset_t signals;
  sigemptyset(&signals);
  for (int s : {SIGHUP, SIGTERM, SIGINT}) sigaddset(&signals, s);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  OpenedSource source;
  Processor processor;
  try {
    source = open_source(config, log_source_message);
    if (!overrides.record.empty())
      source.source = std::make_unique<RecordingSource>(std::move(source.source), overrides.record,
                                                        kRecordModeOptions, log_source_message);
    processor = make_processor(source.source->rig(), config, estimate);
  } catch (const StartupError& e) {
    spdlog::error("{}", e.what());
    return e.code();
  }
  ServiceOptions options = service_options(config, overrides, source, *inherited);
  options.threads = processor.threads;
  const std::string description = source.source->describe();
  Service service(std::move(source.source), processor.process, options);
  try {
    service.start();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitCantCreate;
  }
  log_serving(options, service, *inherited, description, processor.description);
  if (options.http)
    spdlog::info("http and websocket on {}:{}, page from {}", options.http->host, service.http_port(),
                 options.http->web_root);
  notify_ready();
  return signal_loop(signals, overrides, config, service, processor);
}

}  // namespace

int run_probelessd(int argc, char** argv) {
  CLI::App app{"probelessd: serves live outdoor illumination estimates as newline-delimited JSON"};
  std::string config_file, check_file;
  Overrides o;
  bool no_estimate = false;
  double rate = 0;
  std::size_t wait_clients = 0;
  app.set_version_flag("--version", std::string("probelessd ") + PROBELESS_VERSION + " (protocol " +
                                        std::to_string(publish::kProtoMajor) + "." +
                                        std::to_string(publish::kProtoMinor) + ")");
  app.add_option("--config", config_file, "TOML config file (see /etc/probeless/probeless.toml)");
  app.add_option("--check-config", check_file,
                 "validate a config file as start-up does (site, sockets, pipeline, source): prints ok or "
                 "the error and exits with its code");
  app.add_option("--replay", o.replay, "replay a recording directory instead of [source]");
  auto* rate_opt =
      app.add_option("--rate", rate, "replay speed factor (1 = as recorded)")->check(CLI::PositiveNumber);
  auto* max_opt =
      app.add_flag("--max-rate", o.max_rate, "replay as fast as processing allows, dropping nothing");
  rate_opt->excludes(max_opt);
  app.add_flag("--loop", o.loop, "restart the replay at its end");
  app.add_option("--socket", o.socket, "unix socket path (overrides [service] socket)");
  app.add_option("--tcp", o.tcp, "TCP listen address HOST:PORT (overrides [service] tcp_address/tcp_port)");
  app.add_option("--log-level", o.log_level, "trace, debug, info, warning, error, critical");
  auto* wait_opt = app.add_option("--wait-clients", wait_clients, "start the source once N clients watch");
  app.add_flag("--no-estimate", no_estimate,
               "publish frames without running the estimator (transport tests)");
  app.add_option("--record", o.record, "also write the frames to a recording directory (crash-safe)");
  bool list = false;
  app.add_flag("--list-sources", list,
               "list the built-in source and encoder back ends and the devices they find (with --config: "
               "where its USB encoders are)");
  app.footer(
      "Exit codes: 0 replay finished or stopped by a signal; 64 usage; 66 no usable source; 73 cannot create "
      "the socket; 74 the source failed while running; 78 invalid configuration; 1 anything else.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  }
  if (rate_opt->count()) o.rate = rate;
  if (wait_opt->count()) o.wait_clients = wait_clients;
  if (list) return print_sources(config_file);
  install_journal_logger(spdlog::level::info);
  if (!check_file.empty()) return check_config(check_file, o);

  ServiceConfig config;
  try {
    config = load_checked(config_file, o);
  } catch (const StartupError& e) {
    spdlog::error("{}", e.what());
    return e.code();
  }
  spdlog::default_logger()->set_level(level_of(config));
  return serve(o, std::move(config), !no_estimate);
}

}  // namespace probeless::service
