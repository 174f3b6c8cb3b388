#include "systemd_notify.hpp"

#include <systemd/sd-daemon.h>

#include <cstdio>

namespace probeless::service {

void notify_ready() { sd_notify(0, "READY=1"); }
void notify_stopping() { sd_notify(0, "STOPPING=1"); }
void notify_status(const std::string& text) { sd_notify(0, ("STATUS=" + text).c_str()); }

std::string status_line(const publish::StatusInfo& s) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s: %.1f fps, latency %.0f ms, %llu clients, dropped %llu/%llu/%llu",
                to_string(s.source_state), s.fps, s.latency_ms, static_cast<unsigned long long>(s.clients),
                static_cast<unsigned long long>(s.dropped_capture),
                static_cast<unsigned long long>(s.dropped_publish),
                static_cast<unsigned long long>(s.client_drops));
  return buf;
}

Watchdog::Watchdog() {
  uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0) interval_ = std::chrono::microseconds(usec / 4);
}

void Watchdog::kick() {
  if (!enabled()) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < interval_) return;
  last_ = now;
  sd_notify(0, "WATCHDOG=1");
}

}  // namespace probeless::service
