#include "probeless/client.hpp"

#include <asio.hpp>

#include <stdexcept>

namespace probeless::publish {

struct LineClient::Impl {
  asio::io_context io;
  asio::generic::stream_protocol::socket socket{io};
  asio::streambuf in;
  bool closed = false;
};

LineClient::LineClient(const Endpoint& endpoint) : impl_(std::make_unique<Impl>()) {
  auto& socket = impl_->socket;
  auto& io = impl_->io;
  try {
    if (!endpoint.unix_path.empty()) {
      const asio::generic::stream_protocol::endpoint ep{
          asio::local::stream_protocol::endpoint(endpoint.unix_path)};
      socket.connect(ep);
    } else {
      asio::ip::tcp::resolver resolver(io);
      const auto results = resolver.resolve(endpoint.tcp_host, std::to_string(endpoint.tcp_port),
                                            asio::ip::tcp::resolver::numeric_service);
      if (results.empty()) throw std::runtime_error("address not found");
      socket.connect(asio::generic::stream_protocol::endpoint(results.begin()->endpoint()));
    }
  } catch (const asio::system_error& e) {
    throw std::runtime_error("cannot connect to " + endpoint.describe() + ": " + e.code().message());
  }
}

LineClient::~LineClient() = default;

bool LineClient::closed() const { return impl_->closed; }

std::optional<std::string> LineClient::read_line(std::chrono::milliseconds timeout) {
  auto& socket = impl_->socket;
  auto& io = impl_->io;
  auto& in = impl_->in;
  if (impl_->closed) return std::nullopt;
  bool done = false;
  asio::error_code result;
  std::size_t length = 0;
  asio::async_read_until(socket, in, '\n', [&](asio::error_code ec, std::size_t n) {
    done = true;
    result = ec;
    length = n;
  });
  io.restart();
  io.run_for(timeout);
  if (!done) {
    socket.cancel();
    io.restart();
    io.run();  // completes the cancelled read
    return std::nullopt;
  }
  if (result) {
    impl_->closed = true;
    return std::nullopt;
  }
  std::string line(asio::buffers_begin(in.data()),
                   asio::buffers_begin(in.data()) + static_cast<long>(length));
  in.consume(length);
  if (!line.empty() && line.back() == '\n') line.pop_back();
  return line;
}

void LineClient::send_line(const std::string& line) { send_raw(line + "\n"); }

void LineClient::send_raw(const std::string& bytes) { asio::write(impl_->socket, asio::buffer(bytes)); }

void LineClient::shutdown_send() { impl_->socket.shutdown(asio::socket_base::shutdown_send); }

}  // namespace probeless::publish
