#include "probeless/client.hpp"

#include <nlohmann/json.hpp>

#include <ostream>
#include <thread>

namespace probeless::publish {

int run_client_request(const Endpoint& endpoint, const ClientRequest& r, std::ostream& out,
                       std::ostream& err) {
  LineClient client(endpoint);
  const auto wait = r.timeout.count() > 0 ? r.timeout : std::chrono::hours(24 * 365);
  long printed = 0;
  client.send_line(r.line);
  while (r.count == 0 || printed < r.count) {
    const auto line = client.read_line(wait);
    if (!line) {
      if (client.closed()) {
        if (r.count == 0) return 0;
        err << "the server closed the connection\n";
      } else {
        err << "no answer from " << endpoint.describe() << " within " << r.timeout.count() << " ms\n";
      }
      return 1;
    }
    const nlohmann::json j = nlohmann::json::parse(*line, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      err << "not a JSON object from the server: " << line->substr(0, 200) << "\n";
      return 1;
    }
    const std::string cls = j.value("class", "");
    if (cls == "ERROR") {
      err << "server error: " << j.value("message", "") << "\n";
      return 1;
    }
    if (cls != r.answer_class) continue;  // VERSION, WATCH acknowledgements
    out << (r.json_lines ? j.dump() : j.dump(2)) << "\n" << std::flush;
    ++printed;
    if (r.repeat && (r.count == 0 || printed < r.count)) {
      std::this_thread::sleep_for(r.interval);
      client.send_line(r.line);
    }
  }
  return 0;
}

}  // namespace probeless::publish
