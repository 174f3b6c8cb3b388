// A USB counter device through libusb-1.0: found by vendor/product (and
// serial), picked up when plugged in (hotplug callbacks, and a scan once a
// second while it is not open: a device that failed or was reset without
// being unplugged is found again too), read with one interrupt (or bulk)
// transfer always in flight on the first IN endpoint of interface 0.
#pragma once

#include "encoder/encoder_settings.hpp"
#include "encoder/usb_transport.hpp"

#include <libusb.h>

#include <chrono>

namespace probeless::drivers {

class LibusbTransport : public UsbTransport {
 public:
  // std::runtime_error when libusb cannot be initialised. An absent device is
  // not an error: wait() reports it when it arrives.
  explicit LibusbTransport(UsbDeviceId id);
  ~LibusbTransport() override;
  LibusbTransport(const LibusbTransport&) = delete;
  LibusbTransport& operator=(const LibusbTransport&) = delete;

  std::vector<UsbEvent> wait(std::chrono::milliseconds timeout) override;
  std::string describe() const override;

  // Whether this libusb reports arrivals and departures (otherwise only the
  // scan finds a device, and only a failing transfer shows it has gone).
  bool hotplug() const { return hotplug_; }
  // The devices on the bus with the vendor and product ids, "bus B device D".
  std::vector<std::string> matching_devices() const override;

 private:
  static int LIBUSB_CALL on_hotplug(libusb_context*, libusb_device* device, libusb_hotplug_event event,
                                    void* self);
  static void LIBUSB_CALL on_transfer(libusb_transfer* transfer);
  void scan();
  void try_open(libusb_device* device, std::vector<UsbEvent>& out);
  std::string open_and_claim(libusb_device* device, libusb_device_handle*& handle);
  void close(const std::string& why, std::vector<UsbEvent>& out);

  UsbDeviceId id_;
  libusb_context* context_ = nullptr;
  bool hotplug_ = false;
  libusb_hotplug_callback_handle hotplug_handle_{};
  std::vector<libusb_device*> candidates_;  // referenced; from hotplug or a scan, tried in wait()
  libusb_device* device_ = nullptr;         // the open device (referenced)
  libusb_device_handle* handle_ = nullptr;
  libusb_transfer* transfer_ = nullptr;
  bool in_flight_ = false;
  std::vector<unsigned char> buffer_;
  std::vector<UsbEvent> received_;  // appended by the callbacks during event handling
  std::string lost_;                // why the open device is gone ("" while it is fine)
  std::string last_unusable_;
  std::chrono::steady_clock::time_point next_scan_{};
};

}  // namespace probeless::drivers
