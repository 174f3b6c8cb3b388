#include "encoder/encoder_angles.hpp"

#include "drivers/encoder/scripted_edges.hpp"
#include "encoder/gpiod_edge_reader.hpp"

#include <gtest/gtest.h>

namespace probeless::drivers {
namespace {

using test::forward;
using test::ScriptedEdges;

TEST(EncoderAngles, PanAndTiltFollowTheirOwnLines) {
  auto reader = std::make_unique<ScriptedEdges>(std::map<unsigned, bool>{});
  ScriptedEdges& edges = *reader;
  EncoderAxis pan{4, 5, std::nullopt, {}}, tilt{6, 7, std::nullopt, {}};
  pan.decoder.counts_per_rev = 400;  // 0.9 degrees a count
  tilt.decoder.counts_per_rev = 400;
  tilt.decoder.offset_deg = -10;
  EncoderAngles angles(std::move(reader), pan, tilt);
  edges.push(forward(4, 5, 40, 0));   // pan +36 degrees
  edges.push(forward(6, 7, 20, 50));  // tilt +18 degrees
  edges.drain();
  const std::optional<AngleSample> s = angles.latest();
  ASSERT_TRUE(s);
  ASSERT_TRUE(s->pan_deg && s->tilt_deg);
  EXPECT_NEAR(*s->pan_deg, 36.0, 1e-9);
  EXPECT_NEAR(*s->tilt_deg, 8.0, 1e-9);
  EXPECT_LT(std::abs(seconds_between(s->t, std::chrono::time_point_cast<std::chrono::nanoseconds>(
                                               std::chrono::system_clock::now()))),
            5.0);
}

TEST(EncoderAngles, AnAxisWithMissedEdgesReadsAsAbsent) {
  auto reader = std::make_unique<ScriptedEdges>(std::map<unsigned, bool>{});
  ScriptedEdges& edges = *reader;
  EncoderAngles angles(std::move(reader), EncoderAxis{0, 1, std::nullopt, {}}, std::nullopt);
  edges.push({{0, true, 0}, {0, true, 1000}});  // A rose twice: its fall was lost
  edges.drain();
  const auto s = angles.latest();
  ASSERT_TRUE(s);
  EXPECT_FALSE(s->pan_deg);
  EXPECT_FALSE(s->tilt_deg);
  EXPECT_EQ(angles.missed_edges(), 2u);
}

TEST(GpiodEdgeReader, AMissingChipIsAClearError) {
  try {
    GpiodEdgeReader reader("gpiochip-none", {0, 1});
    FAIL() << "opened";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("GPIO chip gpiochip-none"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace probeless::drivers
