// Internal: the HTTP + WebSocket listener (websocketpp on standalone Asio, on
// its own I/O thread). This header is C++17 so that the one translation unit
// compiled with websocketpp (which does not build as C++20) can include it.
//
// Each WebSocket connection is bridged to the line server through a connected
// socket pair: the server adopts one end as an ordinary client, so the
// WebSocket speaks exactly the socket protocol under the same limits (bounded
// queues, slow clients dropped), one text message per line in each direction.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace probeless::publish {

struct HttpReply {
  int status = 200;
  std::string content_type = "text/plain; charset=utf-8";
  std::string body;
};

struct HttpEndpointOptions {
  std::string host = "127.0.0.1";
  std::uint16_t port = 8080;                 // 0: an ephemeral port (see port())
  std::size_t max_clients = 64;              // WebSocket connections; more are refused (close 1008)
  std::size_t max_message_bytes = 4096;      // a longer WebSocket message closes the connection (1009)
  std::size_t max_buffered_bytes = 1 << 20;  // unsent bytes to a client before reading stops for it
  std::size_t max_request_bytes = 8192;      // HTTP request body limit
};

class HttpEndpoint {
 public:
  // adopt: hands one end of a connected socket pair to the line server (it
  // owns and closes the descriptor). get: answers an HTTP GET for a path and
  // its query string (without the '?').
  using AdoptFn = std::function<void(int fd)>;
  using GetFn = std::function<HttpReply(const std::string& path, const std::string& query)>;
  HttpEndpoint(HttpEndpointOptions options, AdoptFn adopt, GetFn get);
  ~HttpEndpoint();
  HttpEndpoint(const HttpEndpoint&) = delete;
  HttpEndpoint& operator=(const HttpEndpoint&) = delete;

  // Listens (throws std::runtime_error naming the address) and runs the thread.
  void start();
  void stop();
  std::uint16_t port() const;
  std::size_t websocket_clients() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace probeless::publish
