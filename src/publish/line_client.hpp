// A small blocking client of the probeless protocol, for the `probeless
// poll|watch|status` commands, the tests and the benchmark: connects over a
// unix socket or TCP and exchanges newline-delimited JSON lines.
#pragma once

#include <asio.hpp>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

namespace probeless::publish {

// Where a daemon listens: a unix socket path, or "HOST:PORT" for TCP.
struct Endpoint {
  std::string unix_path;
  std::string tcp_host;
  std::uint16_t tcp_port = 0;
  std::string describe() const;
};

// Parses "HOST:PORT" (IPv6 as "[::1]:2950"). Throws std::invalid_argument.
Endpoint parse_tcp_endpoint(const std::string& host_port);

class LineClient {
 public:
  // Connects; throws std::runtime_error naming the endpoint on failure.
  explicit LineClient(const Endpoint& endpoint);

  // The next line without its newline; nullopt on timeout or when the server
  // closed the connection (see closed()).
  std::optional<std::string> read_line(std::chrono::milliseconds timeout);
  void send_line(const std::string& line);  // appends the newline
  void send_raw(const std::string& bytes);  // exactly these bytes
  void shutdown_send();                     // half-close: no more requests
  bool closed() const { return closed_; }

 private:
  asio::io_context io_;
  asio::generic::stream_protocol::socket socket_;
  asio::streambuf in_;
  bool closed_ = false;
};

}  // namespace probeless::publish
