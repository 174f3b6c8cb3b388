#include "service/systemd_notify.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

namespace probeless::service {
namespace {

TEST(SystemdNotify, StatusLineSummarises) {
  publish::StatusInfo s;
  s.source_state = SourceState::Replay;
  s.fps = 3.96;
  s.latency_ms = 11.6;
  s.clients = 2;
  s.dropped_capture = 1;
  EXPECT_EQ(status_line(s), "replay: 4.0 fps, latency 12 ms, 2 clients, dropped 1/0/0");
}

TEST(SystemdNotify, WatchdogOffOutsideSystemd) {
  ::unsetenv("WATCHDOG_USEC");
  Watchdog w;
  EXPECT_FALSE(w.enabled());
  w.kick();               // harmless
  notify_status("test");  // no NOTIFY_SOCKET: a no-op
}

}  // namespace
}  // namespace probeless::service
