#include "service/processor.hpp"

#include <gtest/gtest.h>

namespace probeless::service {
namespace {

TEST(Passthrough, CarriesIndexAndTimeWithoutAnEstimate) {
  Frame f;
  f.index = 12;
  f.t = *parse_iso8601_utc("2024-04-18T08:00:03.000Z");
  const FrameReport r = passthrough_report(f, "disabled");
  EXPECT_EQ(r.illumination.frame_index, 12);
  EXPECT_EQ(r.illumination.t, f.t);
  EXPECT_FALSE(r.illumination.valid);
  EXPECT_EQ(r.illumination.reason, "disabled");
}

TEST(Processor, NoEstimateIsAPassthrough) {
  ServiceConfig config;
  const Processor p = make_processor(Rig{}, config, false);
  Frame f;
  f.index = 3;
  EXPECT_EQ(p.process(f, 0)().illumination.frame_index, 3);
  EXPECT_FALSE(p.process(f, 0)().illumination.valid);
  EXPECT_EQ(p.reconfigure(config), "");
}

}  // namespace
}  // namespace probeless::service
