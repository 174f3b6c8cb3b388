// A Server on a temporary unix socket and an ephemeral loopback TCP port.
#pragma once

#include "probeless/client.hpp"
#include "probeless/publish.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

namespace probeless::test {

using namespace std::chrono_literals;
using nlohmann::json;

inline publish::PublishedReport report(std::int64_t index) {
  publish::PublishedReport r;
  r.report.illumination.frame_index = index;
  r.report.illumination.valid = true;
  r.report.illumination.sun_direction_enu = {0, 1, 0};
  r.host_time = std::chrono::time_point_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now());
  return r;
}

// Reads lines until one has the class, skipping others; fails on timeout.
inline json read_class(publish::LineClient& c, const std::string& cls,
                       std::chrono::milliseconds timeout = 5000ms) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    auto line = c.read_line(timeout);
    if (!line) break;
    json j = json::parse(*line, nullptr, false);
    if (!j.is_discarded() && j.value("class", "") == cls) return j;
  }
  ADD_FAILURE() << "no " << cls << " message";
  return json{};
}

struct ServerFixture : ::testing::Test {
  TempDir tmp;
  std::unique_ptr<publish::Server> server;
  publish::StatusInfo status_info;
  std::function<void(const std::string&)> log;  // the server's warnings, when set

  void start(publish::ServerLimits limits = {}) {
    publish::ServerOptions o;
    o.log = log;
    o.unix_path = (tmp.path() / "p.sock").string();
    o.tcp_host = "127.0.0.1";
    o.tcp_port = 0;
    o.limits = limits;
    server = std::make_unique<publish::Server>(o, [this] { return status_info; });
    server->start();
  }
  publish::Endpoint unix_ep() const { return {(tmp.path() / "p.sock").string(), "", 0}; }
  publish::Endpoint tcp_ep() const { return {"", "127.0.0.1", server->tcp_port()}; }

  // Waits (bounded) until the server counts n watchers.
  void wait_watchers(std::size_t n) {
    for (int i = 0; i < 500 && server->watchers() < n; ++i) std::this_thread::sleep_for(10ms);
    ASSERT_EQ(server->watchers(), n);
  }
};

}  // namespace probeless::test
