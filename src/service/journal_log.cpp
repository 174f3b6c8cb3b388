#include "journal_log.hpp"

namespace probeless::service {

int journal_priority(spdlog::level::level_enum level) {
  switch (level) {
    case spdlog::level::critical:
      return 2;
    case spdlog::level::err:
      return 3;
    case spdlog::level::warn:
      return 4;
    case spdlog::level::info:
      return 6;
    default:
      return 7;
  }
}

std::string journal_line(spdlog::level::level_enum level, const std::string& message) {
  std::string line = "<" + std::to_string(journal_priority(level)) + ">";
  // One journal entry per line: keep embedded newlines from splitting it.
  for (char c : message) line += (c == '\n') ? ' ' : c;
  line += '\n';
  return line;
}

std::optional<spdlog::level::level_enum> parse_log_level(const std::string& name) {
  if (name == "trace") return spdlog::level::trace;
  if (name == "debug") return spdlog::level::debug;
  if (name == "info") return spdlog::level::info;
  if (name == "warning" || name == "warn") return spdlog::level::warn;
  if (name == "error" || name == "err") return spdlog::level::err;
  if (name == "critical") return spdlog::level::critical;
  return std::nullopt;
}

void JournalSink::sink_it_(const spdlog::details::log_msg& msg) {
  const std::string line = journal_line(msg.level, std::string(msg.payload.data(), msg.payload.size()));
  std::fwrite(line.data(), 1, line.size(), out_);
  std::fflush(out_);
}

void install_journal_logger(spdlog::level::level_enum level, std::FILE* out) {
  auto logger = std::make_shared<spdlog::logger>("probelessd", std::make_shared<JournalSink>(out));
  logger->set_level(level);
  logger->flush_on(spdlog::level::trace);
  spdlog::set_default_logger(logger);
}

}  // namespace probeless::service
