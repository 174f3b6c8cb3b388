#include "encoder/encoder_settings.hpp"

#include "probeless/error.hpp"

#include <gtest/gtest.h>

namespace probeless::drivers {
namespace {

EncoderSettings parse(const std::string& text) {
  toml::table root = toml::parse(std::string_view(text), std::string_view("probeless.toml"));
  return parse_encoder_settings(*root["source"]["encoders"].as_table(), "probeless.toml");
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(EncoderSettings, ReadsAGpioPanAndAUsbTilt) {
  const EncoderSettings s = parse(R"(
[source.encoders]
hold_ms = 100
[source.encoders.pan]
chip = "gpiochip0"
line_a = 17
line_b = 18
line_index = 27
index_count = 12
debounce_us = 5
counts_per_rev = 8192
offset_deg = -12.5
direction = -1
[source.encoders.tilt]
usb = "1209:7050:A1B2"
usb_counter = 1
counts_per_rev = 4000
)");
  ASSERT_TRUE(s.pan && s.tilt);
  EXPECT_EQ(s.hold, std::chrono::milliseconds(100));
  EXPECT_EQ(s.pan->chip, "gpiochip0");
  EXPECT_EQ(s.pan->line_a, 17u);
  EXPECT_EQ(s.pan->line_b, 18u);
  EXPECT_EQ(s.pan->line_index, 27u);
  EXPECT_EQ(s.pan->decoder.index_count, 12);
  EXPECT_EQ(s.pan->decoder.debounce_ns, 5000);
  EXPECT_EQ(s.pan->decoder.counts_per_rev, 8192);
  EXPECT_EQ(s.pan->decoder.offset_deg, -12.5);
  EXPECT_EQ(s.pan->decoder.direction, -1);
  ASSERT_TRUE(s.tilt->usb);
  EXPECT_EQ(s.tilt->usb->vendor, 0x1209);
  EXPECT_EQ(s.tilt->usb->product, 0x7050);
  EXPECT_EQ(s.tilt->usb->serial, "A1B2");
  EXPECT_EQ(s.tilt->usb->text(), "1209:7050:A1B2");
  EXPECT_EQ(s.tilt->usb_counter, 1u);
  EXPECT_NE(s.pan->device_key(), s.tilt->device_key());
}

TEST(EncoderSettings, MistakesNameTheLineAndKey) {
  EXPECT_NE(error_of("[source.encoders]\nhold_ms = 5\n").find("[source.encoders.pan]"), std::string::npos);
  const std::string both = error_of(R"(
[source.encoders.pan]
chip = "gpiochip0"
usb = "1209:7050"
)");
  EXPECT_NE(both.find("probeless.toml:3"), std::string::npos) << both;
  EXPECT_NE(both.find("either chip"), std::string::npos) << both;
  EXPECT_NE(error_of("[source.encoders.tilt]\nusb = \"12:zz\"\n").find("vendor:product"), std::string::npos);
  EXPECT_NE(error_of("[source.encoders.pan]\nchip = \"c\"\nline_a = 1\n").find("line_b: required"),
            std::string::npos);
  EXPECT_NE(error_of("[source.encoders.pan]\nchip = \"c\"\nline_a = 1\nline_b = 2\nindex_count = 3\n")
                .find("needs line_index"),
            std::string::npos);
  EXPECT_NE(error_of("[source.encoders.pan]\nchip = \"c\"\nline_a = 1\nline_b = 2\ndirection = 0\n")
                .find("1 or -1"),
            std::string::npos);
  EXPECT_NE(
      error_of("[source.encoders.pan]\nchip = \"c\"\nline_a = 1\nline_b = 2\nlines = 3\n").find("lines"),
      std::string::npos);
  const std::string shared = error_of(R"(
[source.encoders.pan]
chip = "c"
line_a = 1
line_b = 2
[source.encoders.tilt]
chip = "c"
line_a = 2
line_b = 3
)");
  EXPECT_NE(shared.find("uses line 2, which pan uses too"), std::string::npos) << shared;
  EXPECT_NE(
      error_of("[source.encoders.pan]\nusb = \"1209:7050\"\n[source.encoders.tilt]\nusb = \"1209:7050\"\n")
          .find("same usb_counter"),
      std::string::npos);
}

#ifdef PROBELESS_WITH_GPIOD
TEST(EncoderSettings, OpeningAMissingGpioChipNamesIt) {
  const EncoderSettings s =
      parse("[source.encoders.pan]\nchip = \"gpiochip-none\"\nline_a = 1\nline_b = 2\n");
  try {
    open_encoders(s, nullptr);
    FAIL() << "opened";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("GPIO chip gpiochip-none"), std::string::npos) << e.what();
  }
}
#endif

}  // namespace
}  // namespace probeless::drivers
