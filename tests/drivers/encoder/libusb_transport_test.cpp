// The real libusb on this machine, which has no USB counter device (and, in
// a container, no USB bus at all): what can be shown without one.
#include "encoder/libusb_transport.hpp"

#include "encoder/encoder_listing.hpp"
#include "encoder/encoder_settings.hpp"
#include "encoder/usb_encoder.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace probeless::drivers {
namespace {

// Ids no device carries (0xffff is reserved).
const UsbDeviceId kNoSuchDevice{0xffff, 0xfffe, ""};

TEST(LibusbTransport, StartsWithoutTheDeviceAndReportsNothing) {
  LibusbTransport usb(kNoSuchDevice);
  EXPECT_TRUE(usb.matching_devices().empty());
  EXPECT_EQ(usb.describe(), "ffff:fffe (not connected)");
  const auto start = std::chrono::steady_clock::now();
  const std::vector<UsbEvent> events = usb.wait(std::chrono::milliseconds(100));
  EXPECT_TRUE(events.empty());
  // The wait is libusb's event handling with that timeout, not a busy return.
  EXPECT_GE(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(90));
}

// --list-sources with a config: the configured device looked for on this bus.
TEST(LibusbTransport, TheSourceListSaysAConfiguredDeviceIsNotFound) {
  const toml::table encoders = toml::parse("[pan]\nusb = \"ffff:fffe\"\n");
  const std::string text = list_encoders(encoders, "p.toml");
  EXPECT_NE(text.find("encoders usb: USB counter devices (libusb"), std::string::npos) << text;
  EXPECT_NE(text.find("  ffff:fffe (pan): not found\n"), std::string::npos) << text;
}

TEST(LibusbTransport, UsesHotplugCallbacksWhereLibusbHasThem) {
  libusb_context* context = nullptr;
  ASSERT_EQ(libusb_init(&context), 0);
  const bool capability = libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG) != 0;
  libusb_exit(context);
  LibusbTransport usb(kNoSuchDevice);
  EXPECT_EQ(usb.hotplug(), capability);
  std::cout << "libusb " << libusb_get_version()->major << "." << libusb_get_version()->minor << "."
            << libusb_get_version()->micro << ": hotplug " << (capability ? "supported" : "not supported")
            << "\n";
}

TEST(LibusbTransport, ASerialNumberIsPartOfTheDescription) {
  LibusbTransport usb(UsbDeviceId{0x1209, 0x7050, "A1B2"});
  EXPECT_EQ(usb.describe(), "1209:7050:A1B2 (not connected)");
}

TEST(LibusbTransport, ConfiguredEncodersWithoutTheirDeviceGiveNoAngles) {
  const toml::table table = toml::parse("[tilt]\nusb = \"ffff:fffe\"\nusb_counter = 1\n");
  std::vector<std::string> messages;
  const std::shared_ptr<AngleSource> angles =
      open_encoders(parse_encoder_settings(table, "probeless.toml"),
                    [&](SourceLogLevel, const std::string& m) { messages.push_back(m); });
  ASSERT_NE(dynamic_cast<UsbEncoderAngles*>(angles.get()), nullptr);
  EXPECT_EQ(dynamic_cast<UsbEncoderAngles&>(*angles).state(), UsbDeviceState::Absent);
  std::this_thread::sleep_for(std::chrono::milliseconds(120));  // two reads of the bus
  EXPECT_FALSE(angles->latest());
  EXPECT_FALSE(
      angles->at(std::chrono::time_point_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now())));
  EXPECT_EQ(angles->describe(), "USB counter ffff:fffe (not connected)");
  EXPECT_TRUE(messages.empty());
}

}  // namespace
}  // namespace probeless::drivers
