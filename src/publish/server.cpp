// The socket server: one Asio I/O thread, one Session per client. All session
// state lives on the I/O thread; other threads only post to it and read atomics.
#include "probeless/publish.hpp"

#include "request.hpp"
#include "smoothing.hpp"

#include <asio.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstring>
#include <deque>
#include <filesystem>
#include <istream>
#include <set>
#include <stdexcept>
#include <thread>

namespace probeless::publish {
namespace {

using Protocol = asio::generic::stream_protocol;
using Line = std::shared_ptr<const std::string>;

Line make_line(const nlohmann::json& j) { return std::make_shared<const std::string>(to_line(j)); }

}  // namespace

class Session;

struct Server::Impl {
  Impl(ServerOptions o, StatusFn s)
      : options(std::move(o)), status_fn(std::move(s)), limits(options.limits) {}

  ServerOptions options;
  StatusFn status_fn;
  asio::io_context io;
  std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work;
  // A listening socket, and the timer that re-arms it after a failed accept.
  struct Listener {
    explicit Listener(asio::io_context& io) : acceptor(io), backoff(io) {}
    asio::basic_socket_acceptor<Protocol> acceptor;
    asio::steady_timer backoff;
    std::uint64_t failures_in_burst = 0;
  };
  std::vector<std::unique_ptr<Listener>> listeners;
  std::thread thread;

  // I/O thread only.
  ServerLimits limits;
  std::set<std::shared_ptr<Session>> sessions;
  std::shared_ptr<const PublishedReport> latest;

  std::atomic<std::size_t> n_clients{0}, n_watchers{0}, queued_total{0}, pending_posts{0};
  std::atomic<std::uint64_t> client_drops{0}, slow_disconnects{0}, accept_errors{0};
  std::atomic<std::uint16_t> port{0};
  bool started = false;
  std::atomic<bool> stopped{false};

  void accept(Listener& listener);
  void accept_failed(Listener& listener, const asio::error_code& ec);
  void add_session(Protocol::socket socket);
  void deliver(const std::shared_ptr<const PublishedReport>& report);
  nlohmann::json status() const;
};

class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(Server::Impl& server, Protocol::socket socket)
      : server_(server), socket_(std::move(socket)), in_(server.limits.max_line_bytes + 1) {}

  void start() {
    enqueue(make_line(version_message()));
    read();
  }

  // A line that must reach the client, or be counted as lost.
  void enqueue(const Line& line) {
    if (closed_) return;
    if (out_.size() >= server_.limits.client_queue) {
      ++server_.client_drops;
      if (++dropped_in_row_ > server_.limits.client_max_dropped) {
        ++server_.slow_disconnects;
        close();
      }
      return;
    }
    out_.push_back(line);
    ++server_.queued_total;
    if (!writing_) write();
  }

  // The answer to a request is never dropped: it is queued even past the limit,
  // and reading stops while the queue is full (see on_read), so a client that
  // pipelines requests without reading is slowed by TCP, and keeps its answers.
  void reply(const Line& line) {
    if (closed_) return;
    out_.push_back(line);
    ++server_.queued_total;
    if (!writing_) write();
  }

  void enqueue_then_close(const Line& line) {
    enqueue(line);
    close_after_flush_ = true;
    if (!writing_) close();
  }

  // A new report: queued when watching and this one is not decimated away.
  // A smoothing client gets its own line; the smoother sees every report, so
  // its time constant does not depend on "every".
  void offer(const std::array<Line, 3>& lines, const PublishedReport& report) {
    if (!watching_) return;
    std::optional<PublishedReport> smoothed;
    if (smoother_) {
      smoothed = report;
      smoothed->report.illumination = smoother_->apply(report.report.illumination);
    }
    if (seen_++ % static_cast<std::uint64_t>(every_) != 0) return;
    if (!smoothed) {
      enqueue(lines[static_cast<int>(frame_)]);
      return;
    }
    nlohmann::json j = illum_message(*smoothed, frame_);
    j["smooth_s"] = smoother_->tau_s();
    enqueue(make_line(j));
  }

  bool watching() const { return watching_; }
  bool smoothing() const { return smoother_.has_value(); }
  VectorFrame frame() const { return frame_; }

  void close() {
    if (closed_) return;
    closed_ = true;
    server_.queued_total -= out_.size();
    out_.clear();
    set_watching(false);
    asio::error_code ec;
    socket_.shutdown(asio::socket_base::shutdown_both, ec);
    socket_.close(ec);
    server_.sessions.erase(shared_from_this());
    server_.n_clients = server_.sessions.size();
  }

 private:
  void set_watching(bool on) {
    if (on && !watching_) ++server_.n_watchers;
    if (!on && watching_) --server_.n_watchers;
    watching_ = on;
  }

  void read() {
    asio::async_read_until(
        socket_, in_, '\n',
        [self = shared_from_this()](asio::error_code ec, std::size_t n) { self->on_read(ec, n); });
  }

  void on_read(asio::error_code ec, std::size_t n) {
    if (closed_) return;
    if (ec == asio::error::not_found) {  // the line outgrew the buffer
      enqueue_then_close(make_line(error_message(
          "request line longer than " + std::to_string(server_.limits.max_line_bytes) + " bytes; closing")));
      return;
    }
    if (ec) {
      // EOF: the client closed its side; deliver what is queued, then close.
      if (writing_ && ec == asio::error::eof)
        close_after_flush_ = true;
      else
        close();
      return;
    }
    std::string line(asio::buffers_begin(in_.data()), asio::buffers_begin(in_.data()) + static_cast<long>(n));
    in_.consume(n);
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    if (!line.empty()) handle(line);
    if (closed_ || close_after_flush_) return;
    if (out_.size() >= server_.limits.client_queue)
      read_paused_ = true;  // on_written resumes once the client has read some
    else
      read();
  }

  void handle(const std::string& line) {
    auto parsed = parse_request(line);
    if (auto* err = std::get_if<std::string>(&parsed)) {
      reply(make_line(error_message(*err)));
      return;
    }
    const Request& r = std::get<Request>(parsed);
    switch (r.kind) {
      case Request::Kind::Poll:
        reply(
            make_line(server_.latest ? illum_message(*server_.latest, r.frame) : no_illum_message(r.frame)));
        break;
      case Request::Kind::Watch:
        set_watching(r.enable);
        every_ = r.every;
        frame_ = r.frame;
        seen_ = 0;
        smoother_.reset();
        if (r.smooth_s > 0) smoother_.emplace(r.smooth_s);
        reply(make_line(nlohmann::json{{"class", "WATCH"},
                                       {"enable", r.enable},
                                       {"every", r.every},
                                       {"frame", to_string(r.frame)},
                                       {"smooth_s", r.smooth_s}}));
        break;
      case Request::Kind::Status:
        reply(make_line(server_.status()));
        break;
      case Request::Kind::Version:
        reply(make_line(version_message()));
        break;
    }
  }

  void write() {
    writing_ = true;
    asio::async_write(
        socket_, asio::buffer(*out_.front()),
        [self = shared_from_this()](asio::error_code ec, std::size_t) { self->on_written(ec); });
  }

  void on_written(asio::error_code ec) {
    writing_ = false;
    if (closed_) return;
    if (ec) {
      close();
      return;
    }
    out_.pop_front();
    --server_.queued_total;
    dropped_in_row_ = 0;
    if (read_paused_ && out_.size() < server_.limits.client_queue && !close_after_flush_) {
      read_paused_ = false;
      read();
    }
    if (!out_.empty())
      write();
    else if (close_after_flush_)
      close();
  }

  Server::Impl& server_;
  Protocol::socket socket_;
  asio::streambuf in_;
  std::deque<Line> out_;
  bool writing_ = false, closed_ = false, close_after_flush_ = false, watching_ = false, read_paused_ = false;
  VectorFrame frame_ = VectorFrame::Enu;
  long every_ = 1;
  std::uint64_t seen_ = 0;
  std::size_t dropped_in_row_ = 0;
  std::optional<LightSmoother> smoother_;
};

void Server::Impl::add_session(Protocol::socket socket) {
  auto session = std::make_shared<Session>(*this, std::move(socket));
  const bool full = sessions.size() >= limits.max_clients;
  sessions.insert(session);
  n_clients = sessions.size();
  if (full) {
    session->enqueue_then_close(
        make_line(error_message("too many clients (" + std::to_string(limits.max_clients) + "); closing")));
  } else {
    session->start();
  }
}

// Accept fails when the process is out of descriptors (EMFILE) or the kernel of
// memory; re-arming at once would spin a core while nothing frees. Wait 10 ms,
// doubling to 1 s, and say so once per burst rather than per failure.
void Server::Impl::accept_failed(Listener& listener, const asio::error_code& ec) {
  ++accept_errors;
  if (listener.failures_in_burst++ == 0 && options.log)
    options.log("accept failed: " + ec.message() + "; retrying with backoff until it succeeds");
  const int doublings = static_cast<int>(std::min<std::uint64_t>(listener.failures_in_burst - 1, 7));
  const auto delay = std::min(std::chrono::milliseconds(10 << doublings), std::chrono::milliseconds(1000));
  listener.backoff.expires_after(delay);
  listener.backoff.async_wait([this, &listener](asio::error_code wait_ec) {
    if (!wait_ec && !stopped && listener.acceptor.is_open()) accept(listener);
  });
}

void Server::Impl::accept(Listener& listener) {
  listener.acceptor.async_accept([this, &listener](asio::error_code ec, Protocol::socket socket) {
    if (stopped || ec == asio::error::operation_aborted) return;
    if (ec) return accept_failed(listener, ec);
    if (listener.failures_in_burst > 0 && options.log)
      options.log("accepting again after " + std::to_string(listener.failures_in_burst) + " failed accepts");
    listener.failures_in_burst = 0;
    add_session(std::move(socket));
    if (listener.acceptor.is_open()) accept(listener);
  });
}

void Server::adopt(int fd) {
  Impl& s = *impl_;
  if (!s.started || s.stopped) {
    ::close(fd);
    return;
  }
  asio::post(s.io, [&s, fd] {
    Protocol::socket socket(s.io);
    asio::error_code ec;
    if (!s.stopped) socket.assign(Protocol(AF_UNIX, 0), fd, ec);
    if (s.stopped || ec) {
      ::close(fd);
      return;
    }
    s.add_session(std::move(socket));
  });
}

void Server::Impl::deliver(const std::shared_ptr<const PublishedReport>& report) {
  latest = report;
  std::array<Line, 3> lines;
  bool need[3] = {false, false, false};
  for (const auto& s : sessions)
    if (s->watching() && !s->smoothing()) need[static_cast<int>(s->frame())] = true;
  for (int f = 0; f < 3; ++f)
    if (need[f]) lines[f] = make_line(illum_message(*report, static_cast<VectorFrame>(f)));
  // offer() may close a session (erasing it from `sessions`), so iterate a copy.
  const std::vector<std::shared_ptr<Session>> targets(sessions.begin(), sessions.end());
  for (const auto& s : targets) s->offer(lines, *report);
}

nlohmann::json Server::Impl::status() const {
  StatusInfo info = status_fn ? status_fn() : StatusInfo{};
  info.clients = n_clients;
  info.watchers = n_watchers;
  info.client_drops = client_drops;
  info.clients_disconnected_slow = slow_disconnects;
  info.accept_errors = accept_errors;
  return status_message(info);
}

Server::Server(ServerOptions options, StatusFn status)
    : impl_(std::make_unique<Impl>(std::move(options), std::move(status))) {}

Server::~Server() { stop(); }

namespace {

void prepare_unix_path(asio::io_context& io, const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_socket(fs::symlink_status(path, ec))) {
    // A socket file left by a daemon that died, or one that is still running?
    asio::local::stream_protocol::socket probe(io);
    asio::error_code cec;
    probe.connect(asio::local::stream_protocol::endpoint(path), cec);
    if (!cec) throw std::runtime_error("unix socket " + path + ": another daemon is listening there");
    fs::remove(path, ec);
  } else if (fs::exists(fs::symlink_status(path, ec))) {
    throw std::runtime_error("unix socket " + path + ": the path exists and is not a socket");
  }
}

std::uint16_t port_of(const Protocol::endpoint& ep) {
  const sockaddr* sa = ep.data();
  if (sa->sa_family == AF_INET) return ntohs(reinterpret_cast<const sockaddr_in*>(sa)->sin_port);
  if (sa->sa_family == AF_INET6) return ntohs(reinterpret_cast<const sockaddr_in6*>(sa)->sin6_port);
  return 0;
}

}  // namespace

namespace {

using Listener = Server::Impl::Listener;

std::unique_ptr<Listener> listen_unix(asio::io_context& io, const ServerOptions& o) {
  try {
    prepare_unix_path(io, o.unix_path);
    const Protocol::endpoint ep(asio::local::stream_protocol::endpoint(o.unix_path));
    auto listener = std::make_unique<Listener>(io);
    listener->acceptor.open(ep.protocol());
    listener->acceptor.bind(ep);
    if (::chmod(o.unix_path.c_str(), o.unix_mode) != 0)
      throw std::runtime_error("cannot set mode of " + o.unix_path);
    listener->acceptor.listen();
    return listener;
  } catch (const asio::system_error& e) {
    throw std::runtime_error("unix socket " + o.unix_path + ": " + e.code().message());
  }
}

std::unique_ptr<Listener> listen_tcp(asio::io_context& io, const ServerOptions& o) {
  const std::string where = o.tcp_host + ":" + std::to_string(o.tcp_port);
  try {
    asio::ip::tcp::resolver resolver(io);
    const auto results =
        resolver.resolve(o.tcp_host, std::to_string(o.tcp_port), asio::ip::tcp::resolver::numeric_service);
    if (results.empty()) throw std::runtime_error("tcp " + where + ": address not found");
    const Protocol::endpoint ep(results.begin()->endpoint());
    auto listener = std::make_unique<Listener>(io);
    listener->acceptor.open(ep.protocol());
    listener->acceptor.set_option(asio::socket_base::reuse_address(true));
    listener->acceptor.bind(ep);
    listener->acceptor.listen();
    return listener;
  } catch (const asio::system_error& e) {
    throw std::runtime_error("tcp " + where + ": " + e.code().message());
  }
}

// A socket some other process (systemd) created, bound and listens on: the
// server only accepts on it, and never unlinks its path.
std::unique_ptr<Listener> adopt_listener(asio::io_context& io, int fd) {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0)
    throw std::runtime_error("inherited descriptor " + std::to_string(fd) + ": " + std::strerror(errno));
  const int family = addr.ss_family;
  if (family != AF_UNIX && family != AF_INET && family != AF_INET6)
    throw std::runtime_error("inherited descriptor " + std::to_string(fd) +
                             ": not a unix or TCP socket (address family " + std::to_string(family) + ")");
  auto listener = std::make_unique<Listener>(io);
  try {
    listener->acceptor.assign(Protocol(family, family == AF_UNIX ? 0 : IPPROTO_TCP), fd);
  } catch (const asio::system_error& e) {
    throw std::runtime_error("inherited descriptor " + std::to_string(fd) + ": " + e.code().message());
  }
  return listener;
}

}  // namespace

void Server::start() {
  Impl& s = *impl_;
  if (s.started) return;
  if (!s.options.unix_path.empty()) s.listeners.push_back(listen_unix(s.io, s.options));
  if (!s.options.tcp_host.empty()) s.listeners.push_back(listen_tcp(s.io, s.options));
  for (int fd : s.options.listen_fds) s.listeners.push_back(adopt_listener(s.io, fd));
  // The bound TCP port (an ephemeral one when 0 was asked for), also of an
  // inherited TCP socket.
  for (const auto& listener : s.listeners) {
    const std::uint16_t port = port_of(listener->acceptor.local_endpoint());
    if (port != 0 && s.port == 0) s.port = port;
  }
  for (auto& listener : s.listeners) s.accept(*listener);
  s.work.emplace(s.io.get_executor());
  s.started = true;
  s.thread = std::thread([&s] { s.io.run(); });
}

void Server::stop() {
  Impl& s = *impl_;
  if (!s.started || s.stopped) return;
  asio::post(s.io, [&s] {
    s.stopped = true;
    for (auto& listener : s.listeners) {
      asio::error_code ec;
      listener->acceptor.close(ec);
      listener->backoff.cancel();
    }
    const std::vector<std::shared_ptr<Session>> all(s.sessions.begin(), s.sessions.end());
    for (const auto& session : all) session->close();
    s.work.reset();
  });
  s.thread.join();
  if (!s.options.unix_path.empty()) {
    std::error_code ec;
    std::filesystem::remove(s.options.unix_path, ec);
  }
}

bool Server::publish(const PublishedReport& report, bool wait_for_room) {
  Impl& s = *impl_;
  if (!s.started || s.stopped) return false;
  // The I/O thread is far faster than any camera; if it ever falls this far
  // behind, drop (or wait) rather than queue without bound.
  constexpr std::size_t kMaxPending = 64;
  while (wait_for_room && s.pending_posts >= kMaxPending && !s.stopped)
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  if (s.pending_posts >= kMaxPending) {
    ++s.client_drops;
    return false;
  }
  ++s.pending_posts;
  auto shared = std::make_shared<const PublishedReport>(report);
  asio::post(s.io, [&s, shared] {
    --s.pending_posts;
    if (!s.stopped) s.deliver(shared);
  });
  return true;
}

void Server::set_limits(const ServerLimits& limits) {
  Impl& s = *impl_;
  if (!s.started) {
    s.limits = limits;
    return;
  }
  asio::post(s.io, [&s, limits] { s.limits = limits; });
}

bool Server::flush(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (impl_->pending_posts > 0 || impl_->queued_total > 0) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

std::uint16_t Server::tcp_port() const { return impl_->port; }
std::size_t Server::clients() const { return impl_->n_clients; }
std::size_t Server::watchers() const { return impl_->n_watchers; }

}  // namespace probeless::publish
