// Minimal HTTP/1.1 and WebSocket (RFC 6455) clients over POSIX sockets, for
// the endpoint's tests: enough to see exactly what goes over the wire.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

namespace probeless::test {

// rcvbuf > 0 shrinks the receive buffer (a client that stops reading fills up early).
inline int connect_loopback(std::uint16_t port, int rcvbuf = 0) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (rcvbuf > 0) ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    throw std::runtime_error("cannot connect to 127.0.0.1:" + std::to_string(port));
  }
  return fd;
}

inline void send_all(int fd, const std::string& data) {
  std::size_t off = 0;
  while (off < data.size()) {
    const ssize_t n = ::send(fd, data.data() + off, data.size() - off, MSG_NOSIGNAL);
    if (n <= 0) throw std::runtime_error("send failed");
    off += static_cast<std::size_t>(n);
  }
}

// Reads up to n bytes, waiting at most `timeout` for each chunk; "" at EOF or timeout.
inline std::string recv_some(int fd, std::size_t n, std::chrono::milliseconds timeout) {
  pollfd p{fd, POLLIN, 0};
  if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return "";
  std::string buf(n, '\0');
  const ssize_t got = ::recv(fd, buf.data(), n, 0);
  if (got <= 0) return "";
  buf.resize(static_cast<std::size_t>(got));
  return buf;
}

struct HttpResponse {
  int status = 0;
  std::string headers, body;
};

inline HttpResponse http_request(std::uint16_t port, const std::string& method, const std::string& path) {
  const int fd = connect_loopback(port);
  send_all(fd, method + " " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
  std::string all;
  for (;;) {
    const std::string chunk = recv_some(fd, 65536, std::chrono::milliseconds(10000));
    if (chunk.empty()) break;
    all += chunk;
  }
  ::close(fd);
  HttpResponse r;
  const std::size_t end = all.find("\r\n\r\n");
  if (all.rfind("HTTP/1.1 ", 0) != 0 || end == std::string::npos) return r;
  r.status = std::stoi(all.substr(9, 3));
  r.headers = all.substr(0, end);
  r.body = all.substr(end + 4);
  return r;
}

// A WebSocket client: text frames, masked as a client must.
class WsClient {
 public:
  explicit WsClient(std::uint16_t port, int rcvbuf = 0) : fd_(connect_loopback(port, rcvbuf)) {
    send_all(fd_,
             "GET /ws HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
             "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n");
    while (buf_.find("\r\n\r\n") == std::string::npos) {
      const std::string c = recv_some(fd_, 4096, std::chrono::milliseconds(5000));
      if (c.empty()) break;
      buf_ += c;
    }
    const std::size_t end = buf_.find("\r\n\r\n");
    handshake_ = buf_.substr(0, end);
    buf_ = end == std::string::npos ? "" : buf_.substr(end + 4);
  }
  ~WsClient() { ::close(fd_); }
  WsClient(const WsClient&) = delete;
  WsClient& operator=(const WsClient&) = delete;

  bool upgraded() const { return handshake_.rfind("HTTP/1.1 101", 0) == 0; }
  const std::string& handshake() const { return handshake_; }

  void send_text(const std::string& payload) {
    std::string f;
    f += static_cast<char>(0x81);
    const std::size_t n = payload.size();
    if (n < 126) {
      f += static_cast<char>(0x80 | n);
    } else if (n < 65536) {
      f += static_cast<char>(0x80 | 126);
      f += static_cast<char>(n >> 8);
      f += static_cast<char>(n & 0xff);
    } else {
      f += static_cast<char>(0x80 | 127);
      for (int i = 7; i >= 0; --i) f += static_cast<char>((n >> (8 * i)) & 0xff);
    }
    const unsigned char mask[4] = {0x12, 0x34, 0x56, 0x78};
    for (unsigned char m : mask) f += static_cast<char>(m);
    for (std::size_t i = 0; i < n; ++i) f += static_cast<char>(payload[i] ^ mask[i % 4]);
    send_all(fd_, f);
  }

  struct Frame {
    int opcode = 0;  // 1 text, 8 close
    std::string payload;
    int close_code() const {
      return payload.size() >= 2
                 ? (static_cast<unsigned char>(payload[0]) << 8) | static_cast<unsigned char>(payload[1])
                 : 0;
    }
  };

  // The next frame from the server, or none within the timeout / at EOF.
  std::optional<Frame> read(std::chrono::milliseconds timeout = std::chrono::milliseconds(5000)) {
    for (;;) {
      if (auto f = parse()) return f;
      const std::string c = recv_some(fd_, 65536, timeout);
      if (c.empty()) return std::nullopt;
      buf_ += c;
    }
  }

  // The next text frame whose JSON "class" is cls (skipping others).
  std::optional<std::string> read_class(const std::string& cls) {
    for (int i = 0; i < 100; ++i) {
      auto f = read();
      if (!f || f->opcode == 8) return std::nullopt;
      if (f->payload.find("\"class\":\"" + cls + "\"") != std::string::npos) return f->payload;
    }
    return std::nullopt;
  }

 private:
  std::optional<Frame> parse() {
    if (buf_.size() < 2) return std::nullopt;
    const auto b = [&](std::size_t i) { return static_cast<unsigned char>(buf_[i]); };
    std::size_t len = b(1) & 0x7f, off = 2;
    if (len == 126) {
      if (buf_.size() < 4) return std::nullopt;
      len = (b(2) << 8) | b(3);
      off = 4;
    } else if (len == 127) {
      if (buf_.size() < 10) return std::nullopt;
      len = 0;
      for (int i = 0; i < 8; ++i) len = (len << 8) | b(2 + static_cast<std::size_t>(i));
      off = 10;
    }
    if (buf_.size() < off + len) return std::nullopt;
    Frame f{b(0) & 0x0f, buf_.substr(off, len)};
    buf_.erase(0, off + len);
    return f;
  }

  int fd_;
  std::string buf_, handshake_;
};

}  // namespace probeless::test
