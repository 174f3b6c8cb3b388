// The bus as a test scripts it: events handed to the reader in order, and the
// devices with the transport's ids that the bus holds.
#pragma once

#include "drivers/encoder/scripted_events.hpp"
#include "encoder/usb_transport.hpp"

#include <string>
#include <utility>
#include <vector>

namespace probeless::drivers::test {

class FakeUsbTransport : public UsbTransport {
 public:
  explicit FakeUsbTransport(std::string ids = "1209:7050", std::vector<std::string> on_bus = {})
      : ids_(std::move(ids)), on_bus_(std::move(on_bus)) {}
  std::vector<UsbEvent> wait(std::chrono::milliseconds timeout) override { return events_.wait(timeout); }
  std::string describe() const override { return ids_ + " (fake)"; }
  std::vector<std::string> matching_devices() const override { return on_bus_; }

  void push(UsbEvent e) { events_.push({std::move(e)}); }
  // Returns once the reader has handled everything pushed.
  void drain() { events_.drain(); }

 private:
  std::string ids_;
  std::vector<std::string> on_bus_;
  ScriptedEvents<UsbEvent> events_;
};

}  // namespace probeless::drivers::test
