#include "encoder/libusb_transport.hpp"

#include "base/device_clock.hpp"
#include "encoder/usb_counter_report.hpp"

#include <algorithm>
#include <stdexcept>

namespace probeless::drivers {
namespace {

constexpr std::chrono::seconds kScanInterval{1};
// Room for the largest report (8 counters) even on an endpoint that says less.
constexpr int kMinBuffer = static_cast<int>(kCounterReportHeader) + 4 * 8;

std::string where(libusb_device* d) {
  return "bus " + std::to_string(libusb_get_bus_number(d)) + " device " +
         std::to_string(libusb_get_device_address(d));
}

std::string error_text(int code) { return std::string(libusb_error_name(code)); }

bool has_ids(libusb_device* d, const UsbDeviceId& id) {
  libusb_device_descriptor desc{};
  return libusb_get_device_descriptor(d, &desc) == 0 && desc.idVendor == id.vendor &&
         desc.idProduct == id.product;
}

// The first interrupt or bulk IN endpoint of interface 0: address and packet size.
std::optional<std::pair<unsigned char, int>> find_in_endpoint(libusb_device* d, bool& interrupt) {
  libusb_config_descriptor* config = nullptr;
  if (libusb_get_active_config_descriptor(d, &config) != 0) return std::nullopt;
  std::optional<std::pair<unsigned char, int>> found;
  if (config->bNumInterfaces > 0 && config->interface[0].num_altsetting > 0) {
    const libusb_interface_descriptor& alt = config->interface[0].altsetting[0];
    for (int i = 0; i < alt.bNumEndpoints && !found; ++i) {
      const libusb_endpoint_descriptor& ep = alt.endpoint[i];
      const int type = ep.bmAttributes & LIBUSB_TRANSFER_TYPE_MASK;
      if ((ep.bEndpointAddress & LIBUSB_ENDPOINT_IN) == 0) continue;
      if (type != LIBUSB_TRANSFER_TYPE_INTERRUPT && type != LIBUSB_TRANSFER_TYPE_BULK) continue;
      interrupt = type == LIBUSB_TRANSFER_TYPE_INTERRUPT;
      found = std::make_pair(ep.bEndpointAddress, static_cast<int>(ep.wMaxPacketSize));
    }
  }
  libusb_free_config_descriptor(config);
  return found;
}

}  // namespace

LibusbTransport::LibusbTransport(UsbDeviceId id) : id_(std::move(id)) {
  const int r = libusb_init(&context_);
  if (r != 0)
    throw std::runtime_error("USB counter " + id_.text() + ": libusb cannot start: " + error_text(r));
  hotplug_ = libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG) != 0;
  // ENUMERATE: a device already plugged in is reported now, as an arrival.
  if (hotplug_ && libusb_hotplug_register_callback(
                      context_,
                      static_cast<libusb_hotplug_event>(LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED |
                                                        LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT),
                      LIBUSB_HOTPLUG_ENUMERATE, id_.vendor, id_.product, LIBUSB_HOTPLUG_MATCH_ANY,
                      &LibusbTransport::on_hotplug, this, &hotplug_handle_) != 0)
    hotplug_ = false;
}

LibusbTransport::~LibusbTransport() {
  std::vector<UsbEvent> ignored;
  if (handle_) close("stopped", ignored);
  for (libusb_device* d : candidates_) libusb_unref_device(d);
  if (hotplug_) libusb_hotplug_deregister_callback(context_, hotplug_handle_);
  libusb_exit(context_);
}

std::string LibusbTransport::describe() const {
  return id_.text() + (handle_ ? " (" + where(device_) + ")" : " (not connected)");
}

// Called inside libusb_handle_events: it may only take note (the device is
// opened, or closed, in wait()).
int LIBUSB_CALL LibusbTransport::on_hotplug(libusb_context*, libusb_device* device,
                                            libusb_hotplug_event event, void* self_ptr) {
  auto* self = static_cast<LibusbTransport*>(self_ptr);
  if (event == LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED)
    self->candidates_.push_back(libusb_ref_device(device));
  else if (device == self->device_ && self->lost_.empty())
    self->lost_ = "unplugged";
  return 0;  // stay registered
}

void LIBUSB_CALL LibusbTransport::on_transfer(libusb_transfer* t) {
  auto* self = static_cast<LibusbTransport*>(t->user_data);
  self->in_flight_ = false;
  if (t->status == LIBUSB_TRANSFER_COMPLETED) {
    UsbEvent e;
    e.kind = UsbEvent::Kind::Report;
    e.t = utc_now();
    e.data.assign(t->buffer, t->buffer + t->actual_length);
    self->received_.push_back(std::move(e));
    if (self->lost_.empty()) {
      const int r = libusb_submit_transfer(t);
      if (r == 0)
        self->in_flight_ = true;
      else
        self->lost_ = "cannot read on: " + error_text(r);
    }
  } else if (t->status != LIBUSB_TRANSFER_CANCELLED && self->lost_.empty()) {
    self->lost_ = t->status == LIBUSB_TRANSFER_NO_DEVICE
                      ? std::string("unplugged")
                      : "transfer failed: " + std::string(libusb_error_name(t->status));
  }
}

void LibusbTransport::scan() {
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(context_, &list);
  for (ssize_t i = 0; i < n; ++i)
    if (has_ids(list[i], id_)) candidates_.push_back(libusb_ref_device(list[i]));
  if (n >= 0) libusb_free_device_list(list, 1);
}

std::vector<std::string> LibusbTransport::matching_devices() const {
  std::vector<std::string> found;
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(context_, &list);
  for (ssize_t i = 0; i < n; ++i)
    if (has_ids(list[i], id_)) found.push_back(where(list[i]));
  if (n >= 0) libusb_free_device_list(list, 1);
  return found;
}

// "" when the device is open with its interface claimed; else why not
// ("serial" when it is another device with the same ids).
std::string LibusbTransport::open_and_claim(libusb_device* device, libusb_device_handle*& handle) {
  int r = libusb_open(device, &handle);
  if (r != 0)
    return "cannot open " + where(device) + ": " + error_text(r) +
           (r == LIBUSB_ERROR_ACCESS ? " (no permission: a udev rule must give probelessd the device)" : "");
  if (!id_.serial.empty()) {
    libusb_device_descriptor desc{};
    unsigned char serial[256] = {};
    libusb_get_device_descriptor(device, &desc);
    if (desc.iSerialNumber == 0 ||
        libusb_get_string_descriptor_ascii(handle, desc.iSerialNumber, serial, sizeof serial - 1) < 0 ||
        id_.serial != reinterpret_cast<const char*>(serial))
      return "serial";
  }
  libusb_set_auto_detach_kernel_driver(handle, 1);
  r = libusb_claim_interface(handle, 0);
  if (r != 0) return "cannot claim interface 0 of " + where(device) + ": " + error_text(r);
  return "";
}

void LibusbTransport::try_open(libusb_device* device, std::vector<UsbEvent>& out) {
  libusb_device_handle* handle = nullptr;
  std::string why = open_and_claim(device, handle);
  bool interrupt = true;
  const auto endpoint = why.empty() ? find_in_endpoint(device, interrupt) : std::nullopt;
  if (why.empty() && !endpoint) why = where(device) + " has no interrupt or bulk IN endpoint on interface 0";
  if (why.empty()) {
    buffer_.assign(static_cast<std::size_t>(std::max(kMinBuffer, endpoint->second)), 0);
    transfer_ = libusb_alloc_transfer(0);
    (interrupt ? libusb_fill_interrupt_transfer : libusb_fill_bulk_transfer)(
        transfer_, handle, endpoint->first, buffer_.data(), static_cast<int>(buffer_.size()),
        &LibusbTransport::on_transfer, this, 0);
    const int r = libusb_submit_transfer(transfer_);
    if (r != 0) {
      why = "cannot read " + where(device) + ": " + error_text(r);
      libusb_free_transfer(transfer_);
      transfer_ = nullptr;
      libusb_release_interface(handle, 0);
    }
  }
  if (!why.empty()) {
    if (handle) libusb_close(handle);
    if (why != "serial" && why != last_unusable_)
      out.push_back(UsbEvent{UsbEvent::Kind::Unusable, {}, utc_now(), why});
    if (why != "serial") last_unusable_ = why;
    return;
  }
  in_flight_ = true;
  handle_ = handle;
  device_ = libusb_ref_device(device);
  lost_.clear();
  last_unusable_.clear();
  out.push_back(UsbEvent{UsbEvent::Kind::Arrived, {}, utc_now(), where(device)});
}

void LibusbTransport::close(const std::string& why, std::vector<UsbEvent>& out) {
  if (in_flight_ && libusb_cancel_transfer(transfer_) == 0) {
    // The cancellation completes in event handling; a device that is gone
    // completes it at once.
    for (int i = 0; i < 100 && in_flight_; ++i) {
      timeval tv{0, 10'000};
      libusb_handle_events_timeout_completed(context_, &tv, nullptr);
    }
  }
  if (!in_flight_) libusb_free_transfer(transfer_);  // else leaked rather than freed while in use
  transfer_ = nullptr;
  in_flight_ = false;
  libusb_release_interface(handle_, 0);
  libusb_close(handle_);
  libusb_unref_device(device_);
  handle_ = nullptr;
  device_ = nullptr;
  out.push_back(UsbEvent{UsbEvent::Kind::Left, {}, utc_now(), why});
  next_scan_ = std::chrono::steady_clock::now() + kScanInterval;
}

std::vector<UsbEvent> LibusbTransport::wait(std::chrono::milliseconds timeout) {
  std::vector<UsbEvent> out;
  if (!handle_ && std::chrono::steady_clock::now() >= next_scan_) {
    scan();
    next_scan_ = std::chrono::steady_clock::now() + kScanInterval;
  }
  while (!handle_ && !candidates_.empty()) {
    libusb_device* d = candidates_.back();
    candidates_.pop_back();
    try_open(d, out);
    libusb_unref_device(d);
  }
  for (libusb_device* d : candidates_) libusb_unref_device(d);  // the device is open already
  candidates_.clear();
  const auto us = std::chrono::duration_cast<std::chrono::microseconds>(timeout).count();
  timeval tv{static_cast<time_t>(us / 1'000'000), static_cast<suseconds_t>(us % 1'000'000)};
  libusb_handle_events_timeout_completed(context_, &tv, nullptr);
  out.insert(out.end(), received_.begin(), received_.end());
  received_.clear();
  if (handle_ && !lost_.empty()) close(lost_, out);
  return out;
}

}  // namespace probeless::drivers
