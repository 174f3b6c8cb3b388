#include "aravis/aravis_settings.hpp"

#include "probeless/error.hpp"
#include "probeless/source_registry.hpp"

#include <gtest/gtest.h>

namespace probeless::drivers {
namespace {

AravisSettings parse(const std::string& text) { return parse_aravis_settings(toml::parse(text), "p.toml"); }

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(AravisSettings, ReadsEveryKey) {
  const AravisSettings s = parse(R"(rig = "/r.json"
devices = ["L", "R"]
layout = "pair"
pixel_format = "BayerRG8"
width = 640
height = 480
exposure_us = 8000
gain_db = 2.5
frame_rate = 30
packet_size = 8192
buffers = 12
pair_tolerance_us = 250
frame_timeout_ms = 700
reconnect_max_ms = 900
fake = true
)");
  EXPECT_EQ(s.rig_file, "/r.json");
  ASSERT_EQ(s.devices.size(), 2u);
  EXPECT_EQ(s.devices[1].id, "R");
  EXPECT_EQ(s.layout, StereoLayout::Pair);
  EXPECT_EQ(s.devices[0].pixel_format, "BayerRG8");
  EXPECT_EQ(s.devices[1].width, 640);
  EXPECT_EQ(s.devices[1].height, 480);
  EXPECT_DOUBLE_EQ(*s.devices[1].exposure_us, 8000);
  EXPECT_DOUBLE_EQ(*s.devices[1].gain_db, 2.5);
  EXPECT_DOUBLE_EQ(*s.devices[1].frame_rate, 30);
  EXPECT_EQ(s.devices[1].packet_size, 8192);
  EXPECT_EQ(s.devices[1].buffers, 12);
  EXPECT_EQ(s.pair_tolerance_ns, 250'000);
  EXPECT_EQ(s.reconnect.frame_timeout, std::chrono::milliseconds(700));
  EXPECT_EQ(s.reconnect.max_retry, std::chrono::milliseconds(900));
  EXPECT_TRUE(s.fake_interface);
  EXPECT_EQ(parse("rig = \"r\"\ndevices = \"Fake_1\"\n").layout, StereoLayout::SideBySide);
}

TEST(AravisSettings, ErrorsNameTheLineAndKey) {
  EXPECT_NE(error_of("devices = [\"a\"]\n").find("[source.aravis] rig: required"), std::string::npos);
  EXPECT_NE(error_of("rig = \"r\"\n").find("devices: expected one camera id, or two"), std::string::npos);
  EXPECT_NE(error_of("rig = \"r\"\ndevices = [\"a\", \"b\"]\nlayout = \"side_by_side\"\n")
                .find("p.toml:3: [source.aravis] layout: \"pair\" takes two devices"),
            std::string::npos);
  EXPECT_NE(error_of("rig = \"r\"\ndevices = [\"a\"]\nlayout = \"stacked\"\n").find("layout: expected"),
            std::string::npos);
  EXPECT_NE(error_of("rig = \"r\"\ndevices = [\"a\"]\npacket_size = 100\n")
                .find("p.toml:3: [source.aravis] packet_size"),
            std::string::npos);
  EXPECT_NE(error_of("rig = \"r\"\ndevices = [\"a\"]\nexposure = 5\n")
                .find("[source.aravis] exposure: unknown key"),
            std::string::npos);
}

TEST(AravisSettings, CheckingTheSourceReadsTheRigFile) {
  ASSERT_NE(find_source_kind("aravis"), nullptr);
  const toml::table options = toml::parse("rig = \"/nonexistent/rig.json\"\ndevices = [\"a\"]\n");
  try {
    check_source("aravis", options, "p.toml", 1);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rig.json: cannot read the rig file"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace probeless::drivers
