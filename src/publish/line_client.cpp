#include "line_client.hpp"

#include <stdexcept>

namespace probeless::publish {

std::string Endpoint::describe() const {
  return unix_path.empty() ? "tcp " + tcp_host + ":" + std::to_string(tcp_port) : "unix " + unix_path;
}

Endpoint parse_tcp_endpoint(const std::string& host_port) {
  const auto colon = host_port.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 >= host_port.size())
    throw std::invalid_argument("expected HOST:PORT, got \"" + host_port + "\"");
  Endpoint e;
  e.tcp_host = host_port.substr(0, colon);
  if (e.tcp_host.size() > 2 && e.tcp_host.front() == '[' && e.tcp_host.back() == ']')
    e.tcp_host = e.tcp_host.substr(1, e.tcp_host.size() - 2);
  const std::string port = host_port.substr(colon + 1);
  if (port.find_first_not_of("0123456789") != std::string::npos || port.size() > 5 || std::stoi(port) > 65535)
    throw std::invalid_argument("bad port \"" + port + "\" in \"" + host_port + "\"");
  e.tcp_port = static_cast<std::uint16_t>(std::stoi(port));
  return e;
}

LineClient::LineClient(const Endpoint& endpoint) : socket_(io_) {
  try {
    if (!endpoint.unix_path.empty()) {
      const asio::generic::stream_protocol::endpoint ep{
          asio::local::stream_protocol::endpoint(endpoint.unix_path)};
      socket_.connect(ep);
    } else {
      asio::ip::tcp::resolver resolver(io_);
      const auto results = resolver.resolve(endpoint.tcp_host, std::to_string(endpoint.tcp_port),
                                            asio::ip::tcp::resolver::numeric_service);
      if (results.empty()) throw std::runtime_error("address not found");
      socket_.connect(asio::generic::stream_protocol::endpoint(results.begin()->endpoint()));
    }
  } catch (const asio::system_error& e) {
    throw std::runtime_error("cannot connect to " + endpoint.describe() + ": " + e.code().message());
  }
}

std::optional<std::string> LineClient::read_line(std::chrono::milliseconds timeout) {
  if (closed_) return std::nullopt;
  bool done = false;
  asio::error_code result;
  std::size_t length = 0;
  asio::async_read_until(socket_, in_, '\n', [&](asio::error_code ec, std::size_t n) {
    done = true;
    result = ec;
    length = n;
  });
  io_.restart();
  io_.run_for(timeout);
  if (!done) {
    socket_.cancel();
    io_.restart();
    io_.run();  // completes the cancelled read
    return std::nullopt;
  }
  if (result) {
    closed_ = true;
    return std::nullopt;
  }
  std::string line(asio::buffers_begin(in_.data()),
                   asio::buffers_begin(in_.data()) + static_cast<long>(length));
  in_.consume(length);
  if (!line.empty() && line.back() == '\n') line.pop_back();
  return line;
}

void LineClient::send_line(const std::string& line) { send_raw(line + "\n"); }

void LineClient::send_raw(const std::string& bytes) { asio::write(socket_, asio::buffer(bytes)); }

void LineClient::shutdown_send() { socket_.shutdown(asio::socket_base::shutdown_send); }

}  // namespace probeless::publish
