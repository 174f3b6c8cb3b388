// Parsing of one client request line: {"cmd": "poll" | "watch" | "status" | "version", ...}.
#pragma once

#include "probeless/publish.hpp"

#include <string>
#include <string_view>
#include <variant>

namespace probeless::publish {

struct Request {
  enum class Kind { Poll, Watch, Status, Version };
  Kind kind = Kind::Poll;
  VectorFrame frame = VectorFrame::Enu;  // poll, watch
  bool enable = true;                    // watch
  long every = 1;                        // watch: push every N-th report
  double smooth_s = 0;                   // watch: smoothing time constant (s), 0 = none
};

// A request, or the text of the ERROR to answer with. Strict: unknown
// commands, unknown keys and wrong types are errors (so typos are noticed).
std::variant<Request, std::string> parse_request(std::string_view line);

}  // namespace probeless::publish
