#include "probeless/client.hpp"

#include "probeless/publish.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless::publish {
namespace {

PublishedReport a_report() {
  PublishedReport r;
  Illumination& il = r.report.illumination;
  il.valid = true;
  il.frame_index = 42;
  il.model = LightModel::SunUniformSky;
  il.sun_presence = SunPresence::Present;
  il.sun_present = true;
  il.sun_direction_enu = {0, 0.6, 0.8};
  il.sun_irradiance = {3, 2, 1};
  il.ratio_sun_over_sky = {4, 3, 2};
  il.confidence = 0.75;
  for (std::size_t i = 0; i < il.sh_enu.size(); ++i) {
    il.sh_enu[i] = static_cast<float>(i) / 10.0f;
    il.sh_ambient_enu[i] = static_cast<float>(i) / 20.0f;
  }
  return r;
}

// The reading is what the daemon's own message says, field for field.
TEST(IllumReading, ReadsTheDaemonsOwnMessage) {
  const std::string line = to_line(illum_message(a_report(), VectorFrame::Enu));
  const auto r = parse_illum(line);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->valid);
  EXPECT_EQ(r->frame_index, 42);
  EXPECT_EQ(r->frame, "enu");
  EXPECT_EQ(r->model, "sun_uniform_sky");
  ASSERT_TRUE(r->sun_present);
  EXPECT_TRUE(*r->sun_present);
  EXPECT_NEAR(r->sun_direction[1], 0.6, 1e-9);
  EXPECT_NEAR(r->sun_direction[2], 0.8, 1e-9);
  EXPECT_DOUBLE_EQ(r->ratio_sun_over_sky[0], 4);
  EXPECT_DOUBLE_EQ(r->confidence, 0.75);
  for (std::size_t i = 0; i < 27; ++i) {
    EXPECT_NEAR(r->sh_total[i], static_cast<double>(i) / 10.0, 1e-6) << i;
    EXPECT_NEAR(r->sh_ambient[i], static_cast<double>(i) / 20.0, 1e-6) << i;
  }
  EXPECT_EQ(r->json, line);
}

TEST(IllumReading, UndecidedSunAndTheAnswerBeforeTheFirstFrame) {
  PublishedReport r = a_report();
  r.report.illumination.sun_presence = SunPresence::Unknown;
  EXPECT_FALSE(parse_illum(to_line(illum_message(r, VectorFrame::Yup)))->sun_present);
  const auto none = parse_illum(to_line(no_illum_message(VectorFrame::Yup)));
  ASSERT_TRUE(none);
  EXPECT_EQ(none->frame_index, -1);
  EXPECT_EQ(none->time, "");
  EXPECT_FALSE(none->valid);
}

TEST(IllumReading, OtherClassesAreNotReadingsAndBrokenOnesThrow) {
  EXPECT_FALSE(parse_illum(R"({"class":"VERSION","release":"0.1.0"})"));
  EXPECT_FALSE(parse_illum("not json"));
  EXPECT_THROW(parse_illum(R"({"class":"ILLUM","valid":true})"), std::invalid_argument);
  EXPECT_THROW(parse_illum(R"({"class":"ILLUM", truncated)"), std::invalid_argument);
}

}  // namespace
}  // namespace probeless::publish
