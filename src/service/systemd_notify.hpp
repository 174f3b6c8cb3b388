// sd_notify(3) messages to systemd (Type=notify): READY=1 once listening,
// STATUS= lines, WATCHDOG=1 keep-alives, STOPPING=1. All no-ops outside systemd.
#pragma once

#include "probeless/publish.hpp"

#include <chrono>
#include <string>

namespace probeless::service {

void notify_ready();
void notify_stopping();
void notify_status(const std::string& text);
// "replay: 4.0 fps, latency 12 ms, 3 clients, dropped 0/0/0"
std::string status_line(const publish::StatusInfo& status);

// Sends WATCHDOG=1 at most every quarter of WatchdogSec (nothing when the
// watchdog is off). Called from the processing thread, so a hung pipeline
// stops the keep-alives and systemd restarts the daemon.
class Watchdog {
 public:
  Watchdog();
  void kick();
  bool enabled() const { return interval_.count() > 0; }

 private:
  std::chrono::microseconds interval_{0};
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace probeless::service
