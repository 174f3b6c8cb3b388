#include "encoder/encoder_listing.hpp"
#include "drivers/encoder/fake_usb_transport.hpp"

#include <gtest/gtest.h>

#include <map>
#include <stdexcept>

namespace probeless::drivers {
namespace {

using test::FakeUsbTransport;

EncoderSettings settings_of(const std::string& text) {
  return parse_encoder_settings(toml::parse(std::string_view(text), std::string_view("p.toml")), "p.toml");
}

// A bus holding `on_bus` devices for each ids text; remembers which ids were asked for.
struct FakeBus {
  std::map<std::string, std::vector<std::string>> on_bus;
  std::vector<std::string> asked;
  UsbTransportFactory factory() {
    return [this](const UsbDeviceId& id) {
      asked.push_back(id.text());
      return std::make_unique<FakeUsbTransport>(id.text(), on_bus[id.text()]);
    };
  }
};

TEST(EncoderListing, AUsbDeviceBothAxesReadIsListedOnceWithWhereItIs) {
  FakeBus bus;
  bus.on_bus["1209:7050"] = {"bus 1 device 4"};
  const auto lines = list_usb_encoders(
      settings_of("[pan]\nusb = \"1209:7050\"\n[tilt]\nusb = \"1209:7050\"\nusb_counter = 1\n"),
      bus.factory());
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0], "1209:7050 (pan, tilt): bus 1 device 4");
  EXPECT_EQ(bus.asked, std::vector<std::string>{"1209:7050"});
}

TEST(EncoderListing, EachDeviceWithItsIdsSerialAndWhetherItIsThere) {
  FakeBus bus;
  bus.on_bus["16c0:05dc"] = {"bus 1 device 4", "bus 2 device 9"};
  const auto lines = list_usb_encoders(
      settings_of("[pan]\nusb = \"16c0:05dc\"\n[tilt]\nusb = \"1209:7051:AB12\"\n"), bus.factory());
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "16c0:05dc (pan): bus 1 device 4; bus 2 device 9");
  EXPECT_EQ(lines[1], "1209:7051:AB12 (tilt): not found");
}

TEST(EncoderListing, GpioAxesAreNotUsbDevices) {
  FakeBus bus;
  const auto lines =
      list_usb_encoders(settings_of("[pan]\nchip = \"gpiochip0\"\nline_a = 1\nline_b = 2\n"), bus.factory());
  EXPECT_TRUE(lines.empty());
  EXPECT_TRUE(bus.asked.empty());
}

TEST(EncoderListing, ABusThatCannotBeReadSaysWhy) {
  const auto lines = list_usb_encoders(settings_of("[tilt]\nusb = \"1209:7050\"\n"),
                                       [](const UsbDeviceId&) -> std::unique_ptr<UsbTransport> {
                                         throw std::runtime_error("libusb_init: LIBUSB_ERROR_OTHER");
                                       });
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0], "1209:7050 (tilt): cannot look: libusb_init: LIBUSB_ERROR_OTHER");
}

TEST(EncoderListing, TheListNamesBothEncoderBackEnds) {
  const std::string text = list_encoders(toml::table{}, "");
  EXPECT_NE(text.find("encoders gpio:"), std::string::npos) << text;
  EXPECT_NE(text.find("encoders usb:"), std::string::npos) << text;
}

}  // namespace
}  // namespace probeless::drivers
