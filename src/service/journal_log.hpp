// Logging to stderr in the format journald reads from services (sd-daemon(3)):
// each line starts with "<N>", N the syslog priority (3 = error ... 7 = debug),
// so `journalctl -p warning` filters properly. Without systemd the prefixes are
// harmless and still say the severity.
#pragma once

#include <spdlog/sinks/base_sink.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <mutex>
#include <optional>
#include <string>

namespace probeless::service {

// syslog priority of an spdlog level: critical 2, error 3, warn 4, info 6, debug/trace 7.
int journal_priority(spdlog::level::level_enum level);
// "<6>message\n"
std::string journal_line(spdlog::level::level_enum level, const std::string& message);
// "warning" (config spelling) and spdlog's own names; nullopt when unknown.
std::optional<spdlog::level::level_enum> parse_log_level(const std::string& name);

class JournalSink : public spdlog::sinks::base_sink<std::mutex> {
 public:
  explicit JournalSink(std::FILE* out = stderr) : out_(out) {}

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override;
  void flush_() override { std::fflush(out_); }

 private:
  std::FILE* out_;
};

// Makes a JournalSink logger the default spdlog logger, at `level`.
void install_journal_logger(spdlog::level::level_enum level, std::FILE* out = stderr);

}  // namespace probeless::service
