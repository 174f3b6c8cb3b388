#include "probeless/client.hpp"

#include <nlohmann/json.hpp>

#include <stdexcept>

namespace probeless::publish {

Client::Client(const Endpoint& endpoint, std::chrono::milliseconds timeout)
    : lines_(endpoint), timeout_(timeout) {}

// Skips other classes (the VERSION greeting, WATCH acknowledgements); an
// ERROR or a closed connection throws.
std::optional<std::string> Client::next_of_class(const std::string& cls) {
  for (;;) {
    const auto line = lines_.read_line(timeout_);
    if (!line) {
      if (lines_.closed()) throw std::runtime_error("probelessd closed the connection");
      return std::nullopt;
    }
    const nlohmann::json j = nlohmann::json::parse(*line, nullptr, false);
    if (j.is_discarded() || !j.is_object()) continue;
    const std::string got = j.value("class", "");
    if (got == "ERROR") throw std::runtime_error("probelessd: " + j.value("message", std::string("error")));
    if (got == cls) return line;
  }
}

std::optional<IllumReading> Client::poll(const std::string& frame) {
  lines_.send_line(nlohmann::json{{"cmd", "poll"}, {"frame", frame}}.dump());
  const auto line = next_of_class("ILLUM");
  if (!line) throw std::runtime_error("no answer to poll within " + std::to_string(timeout_.count()) + " ms");
  std::optional<IllumReading> r = parse_illum(*line);
  if (r && r->frame_index < 0) return std::nullopt;
  return r;
}

void Client::watch(long every, const std::string& frame) {
  lines_.send_line(
      nlohmann::json{{"cmd", "watch"}, {"enable", true}, {"every", every}, {"frame", frame}}.dump());
}

std::optional<IllumReading> Client::next() {
  const auto line = next_of_class("ILLUM");
  if (!line) return std::nullopt;
  return parse_illum(*line);
}

}  // namespace probeless::publish
