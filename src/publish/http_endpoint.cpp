// The HTTP + WebSocket listener (websocketpp, standalone Asio). Compiled as
// C++17: websocketpp 0.8 does not build as C++20.
#include "http_endpoint.hpp"

#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <deque>
#include <map>
#include <stdexcept>
#include <thread>

namespace probeless::publish {
namespace {

using WsServer = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;
using LocalSocket = asio::local::stream_protocol::socket;

constexpr std::size_t kMaxPendingRequestBytes = 64 * 1024;

}  // namespace

// One WebSocket client's bridge to its line-server session (I/O thread only).
class Bridge : public std::enable_shared_from_this<Bridge> {
 public:
  Bridge(HttpEndpoint::Impl& owner, Hdl hdl, LocalSocket socket)
      : owner_(owner), hdl_(std::move(hdl)), socket_(std::move(socket)), timer_(socket_.get_executor()) {}

  void start() { read(); }

  // A request from the client: one line to the server, queued in order.
  void request(const std::string& payload);
  // The client went away: end the session on the server's side too.
  void close() {
    if (closed_) return;
    closed_ = true;
    asio::error_code ec;
    timer_.cancel();
    socket_.close(ec);
  }

 private:
  void read();
  void on_line(asio::error_code ec, std::size_t n);
  void resume_when_drained();
  void write();

  HttpEndpoint::Impl& owner_;
  Hdl hdl_;
  LocalSocket socket_;
  asio::steady_timer timer_;
  asio::streambuf in_;
  std::deque<std::string> out_;
  std::size_t out_bytes_ = 0;
  bool writing_ = false, closed_ = false;
};

struct HttpEndpoint::Impl {
  HttpEndpointOptions options;
  AdoptFn adopt;
  GetFn get;
  asio::io_context io;
  WsServer ws;
  std::thread thread;
  std::map<Hdl, std::shared_ptr<Bridge>, std::owner_less<Hdl>> bridges;
  std::atomic<std::uint16_t> port{0};
  std::atomic<std::size_t> n_ws{0};
  bool started = false;

  void close_client(const Hdl& hdl, websocketpp::close::status::value code, const std::string& why) {
    websocketpp::lib::error_code ec;
    ws.close(hdl, code, why, ec);
  }
  void forget(const Hdl& hdl) {
    auto it = bridges.find(hdl);
    if (it == bridges.end()) return;
    it->second->close();
    bridges.erase(it);
    n_ws = bridges.size();
  }
  void on_open(const Hdl& hdl);
  void on_http(const Hdl& hdl);
};

void Bridge::read() {
  if (closed_) return;
  asio::async_read_until(socket_, in_, '\n', [self = shared_from_this()](asio::error_code ec, std::size_t n) {
    self->on_line(ec, n);
  });
}

void Bridge::on_line(asio::error_code ec, std::size_t n) {
  if (closed_) return;
  if (ec) {
    // The server ended the session (its limits, or it stopped): say so and close.
    owner_.close_client(hdl_, websocketpp::close::status::going_away,
                        "the probeless server closed the session");
    return;
  }
  std::string line(asio::buffers_begin(in_.data()), asio::buffers_begin(in_.data()) + static_cast<long>(n));
  in_.consume(n);
  if (!line.empty() && line.back() == '\n') line.pop_back();
  websocketpp::lib::error_code sec;
  owner_.ws.send(hdl_, line, websocketpp::frame::opcode::text, sec);
  if (sec) {
    close();
    return;
  }
  resume_when_drained();
}

// A client that does not read keeps its messages in websocketpp's buffer; past
// the limit the bridge stops reading, so the server's own bounded queue for
// this session fills, drops and finally disconnects, as for a socket client.
void Bridge::resume_when_drained() {
  websocketpp::lib::error_code ec;
  auto con = owner_.ws.get_con_from_hdl(hdl_, ec);
  if (ec || !con) {
    close();
    return;
  }
  if (con->get_buffered_amount() <= owner_.options.max_buffered_bytes) {
    read();
    return;
  }
  timer_.expires_after(std::chrono::milliseconds(10));
  timer_.async_wait([self = shared_from_this()](asio::error_code wec) {
    if (!wec && !self->closed_) self->resume_when_drained();
  });
}

void Bridge::request(const std::string& payload) {
  if (closed_) return;
  if (out_bytes_ + payload.size() > kMaxPendingRequestBytes) {
    owner_.close_client(hdl_, websocketpp::close::status::policy_violation,
                        "requests sent faster than the server reads them");
    return;
  }
  out_.push_back(payload + "\n");
  out_bytes_ += out_.back().size();
  if (!writing_) write();
}

void Bridge::write() {
  writing_ = true;
  asio::async_write(socket_, asio::buffer(out_.front()),
                    [self = shared_from_this()](asio::error_code ec, std::size_t) {
                      self->writing_ = false;
                      if (self->closed_ || ec) return;
                      self->out_bytes_ -= self->out_.front().size();
                      self->out_.pop_front();
                      if (!self->out_.empty()) self->write();
                    });
}

void HttpEndpoint::Impl::on_open(const Hdl& hdl) {
  int fds[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0) {
    close_client(hdl, websocketpp::close::status::internal_endpoint_error, "cannot create a session");
    return;
  }
  LocalSocket mine(io);
  asio::error_code ec;
  mine.assign(asio::local::stream_protocol(), fds[1], ec);
  if (ec) {
    ::close(fds[0]);
    ::close(fds[1]);
    close_client(hdl, websocketpp::close::status::internal_endpoint_error, "cannot create a session");
    return;
  }
  adopt(fds[0]);
  auto bridge = std::make_shared<Bridge>(*this, hdl, std::move(mine));
  bridges[hdl] = bridge;
  n_ws = bridges.size();
  bridge->start();
}

void HttpEndpoint::Impl::on_http(const Hdl& hdl) {
  auto con = ws.get_con_from_hdl(hdl);
  const std::string method = con->get_request().get_method();
  HttpReply reply;
  if (method != "GET" && method != "HEAD") {
    reply.status = 405;
    reply.body = "only GET is served here\n";
  } else {
    const std::string resource = con->get_resource();
    const std::size_t q = resource.find('?');
    try {
      reply = get(resource.substr(0, q), q == std::string::npos ? "" : resource.substr(q + 1));
    } catch (const std::exception& e) {
      reply.status = 500;
      reply.body = std::string("internal error: ") + e.what() + "\n";
    }
  }
  con->set_status(static_cast<websocketpp::http::status_code::value>(reply.status));
  con->replace_header("Content-Type", reply.content_type);
  con->replace_header("Cache-Control", "no-store");
  if (method == "HEAD") reply.body.clear();
  con->set_body(std::move(reply.body));
}

HttpEndpoint::HttpEndpoint(HttpEndpointOptions options, AdoptFn adopt, GetFn get)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->adopt = std::move(adopt);
  impl_->get = std::move(get);
}

HttpEndpoint::~HttpEndpoint() { stop(); }

void HttpEndpoint::start() {
  Impl& s = *impl_;
  if (s.started) return;
  const std::string where = s.options.host + ":" + std::to_string(s.options.port);
  WsServer& ws = s.ws;
  ws.clear_access_channels(websocketpp::log::alevel::all);
  ws.clear_error_channels(websocketpp::log::elevel::all);
  ws.init_asio(&s.io);
  ws.set_reuse_addr(true);
  ws.set_max_message_size(s.options.max_message_bytes);
  ws.set_max_http_body_size(s.options.max_request_bytes);
  ws.set_validate_handler([&s](Hdl hdl) {
    if (s.bridges.size() < s.options.max_clients) return true;
    auto con = s.ws.get_con_from_hdl(hdl);
    con->set_status(websocketpp::http::status_code::service_unavailable);
    con->set_body("too many WebSocket clients (" + std::to_string(s.options.max_clients) + ")\n");
    return false;
  });
  ws.set_open_handler([&s](Hdl hdl) { s.on_open(hdl); });
  ws.set_close_handler([&s](Hdl hdl) { s.forget(hdl); });
  ws.set_fail_handler([&s](Hdl hdl) { s.forget(hdl); });
  ws.set_message_handler([&s](Hdl hdl, WsServer::message_ptr msg) {
    auto it = s.bridges.find(hdl);
    if (it != s.bridges.end()) it->second->request(msg->get_payload());
  });
  ws.set_http_handler([&s](Hdl hdl) { s.on_http(hdl); });
  try {
    asio::ip::tcp::resolver resolver(s.io);
    const auto results = resolver.resolve(s.options.host, std::to_string(s.options.port),
                                          asio::ip::tcp::resolver::numeric_service);
    if (results.empty()) throw std::runtime_error("http " + where + ": address not found");
    websocketpp::lib::error_code ec;
    ws.listen(results.begin()->endpoint(), ec);
    if (ec) throw std::runtime_error("http " + where + ": " + ec.message());
    ws.start_accept(ec);
    if (ec) throw std::runtime_error("http " + where + ": " + ec.message());
    asio::error_code lec;
    s.port = ws.get_local_endpoint(lec).port();
  } catch (const asio::system_error& e) {
    throw std::runtime_error("http " + where + ": " + e.code().message());
  }
  s.started = true;
  s.thread = std::thread([&s] { s.io.run(); });
}

void HttpEndpoint::stop() {
  Impl& s = *impl_;
  if (!s.started) return;
  s.started = false;
  asio::post(s.io, [&s] {
    websocketpp::lib::error_code ec;
    s.ws.stop_listening(ec);
    const auto all = s.bridges;
    for (const auto& [hdl, bridge] : all) {
      s.close_client(hdl, websocketpp::close::status::going_away, "probelessd is stopping");
      bridge->close();
    }
  });
  // Give the closing handshakes a moment, then end the loop.
  for (int i = 0; i < 50 && s.n_ws > 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  s.io.stop();
  s.thread.join();
}

std::uint16_t HttpEndpoint::port() const { return impl_->port; }
std::size_t HttpEndpoint::websocket_clients() const { return impl_->n_ws; }

}  // namespace probeless::publish
