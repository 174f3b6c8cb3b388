// The body of `probeless poll|watch|status`: send one request, print the
// answers (pretty JSON, or one compact line per object with --json).
#pragma once

#include "line_client.hpp"

#include <chrono>
#include <iosfwd>
#include <string>

namespace probeless::publish {

// --socket PATH or --tcp HOST:PORT (TCP wins when given).
Endpoint client_endpoint(const std::string& socket, const std::string& tcp);

struct ClientRequest {
  std::string line;                          // the request, e.g. {"cmd":"poll"}
  std::string answer_class;                  // printed objects: "ILLUM", "STATUS"
  long count = 1;                            // objects to print; 0 = until the server closes
  bool repeat = false;                       // send the request again for each object (poll, status)
  std::chrono::milliseconds interval{1000};  // between repeats
  bool json_lines = false;
  std::chrono::milliseconds timeout{10000};  // waiting for one answer (0 = forever)
};

// Returns the exit code: 0, or 1 after an ERROR from the server, a timeout or
// a closed connection (said on `err`).
int run_client_request(const Endpoint& endpoint, const ClientRequest& request, std::ostream& out,
                       std::ostream& err);

}  // namespace probeless::publish
