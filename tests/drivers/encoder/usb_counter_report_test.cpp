#include "encoder/usb_counter_report.hpp"

#include <gtest/gtest.h>

namespace probeless::drivers {
namespace {

std::string error_of(std::vector<std::uint8_t> bytes) {
  try {
    parse_counter_report(bytes.data(), bytes.size());
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(parsed)";
}

TEST(UsbCounterReport, ReadsTheCountersFlagsAndSequence) {
  // Two 24-bit counters, sequence 0x1234, counter 1 referenced.
  const std::vector<std::uint8_t> bytes = {0x50, 1,    2,    24,   0x34, 0x12, 0x02, 0,
                                           0x01, 0x02, 0x03, 0xff, 0xfe, 0xff, 0xff, 0x00};
  const CounterReport r = parse_counter_report(bytes.data(), bytes.size());
  EXPECT_EQ(r.bits, 24);
  EXPECT_EQ(r.sequence, 0x1234);
  ASSERT_EQ(r.counters.size(), 2u);
  EXPECT_EQ(r.counters[0], 0x030201u);  // the top byte is beyond 24 bits
  EXPECT_EQ(r.counters[1], 0xfffffeu);
  EXPECT_FALSE(r.referenced[0]);
  EXPECT_TRUE(r.referenced[1]);
  EXPECT_EQ(encode_counter_report(r), (std::vector<std::uint8_t>{0x50, 1, 2, 24, 0x34, 0x12, 0x02, 0, 0x01,
                                                                 0x02, 0x03, 0, 0xfe, 0xff, 0xff, 0}));
}

TEST(UsbCounterReport, AMalformedReportSaysWhatIsWrong) {
  EXPECT_NE(error_of({0x50, 1, 1}).find("3 bytes, shorter than its 8-byte header"), std::string::npos);
  EXPECT_NE(error_of({0x51, 1, 1, 16, 0, 0, 0, 0, 0, 0, 0, 0}).find("type 81"), std::string::npos);
  EXPECT_NE(error_of({0x50, 2, 1, 16, 0, 0, 0, 0, 0, 0, 0, 0}).find("protocol version 2"), std::string::npos);
  EXPECT_NE(error_of({0x50, 1, 0, 16, 0, 0, 0, 0}).find("0 counters"), std::string::npos);
  EXPECT_NE(error_of({0x50, 1, 9, 16, 0, 0, 0, 0}).find("9 counters"), std::string::npos);
  EXPECT_NE(error_of({0x50, 1, 1, 33, 0, 0, 0, 0, 0, 0, 0, 0}).find("33 bits"), std::string::npos);
  EXPECT_NE(error_of({0x50, 1, 2, 16, 0, 0, 0, 0, 0, 0, 0, 0}).find("12 bytes for 2 counters, expected 16"),
            std::string::npos);
  EXPECT_EQ(error_of({0x50, 1, 1, 16, 0, 0, 0, 0, 0, 0, 0, 0}), "(parsed)");
}

}  // namespace
}  // namespace probeless::drivers
