#include "probeless/publish.hpp"
#include "probeless/sh.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless {
namespace {

using nlohmann::json;

Illumination sample() {
  Illumination il;
  il.frame_index = 42;
  il.t = *parse_iso8601_utc("2024-04-18T08:00:01.250Z");
  il.valid = true;
  il.reason = "sun and sky";
  il.model = LightModel::SunUniformSky;
  il.sun_present = il.sun_above_horizon = true;
  il.sun_presence = SunPresence::Present;
  il.sun_direction_enu = {0.6747, -0.4036, 0.6179};
  il.sun_direction_camera = {0.1, -0.2, 0.97};
  il.sun_azimuth_deg = 120.9;
  il.sun_elevation_deg = 38.2;
  il.sun_irradiance = {620, 582.8, 527};
  il.sky_irradiance = {219, 233.1, 252.9};
  il.ratio_sun_over_sky = {2.831, 2.5, 2.084};
  il.shadow_intensity = 0.6;
  for (int i = 0; i < 27; ++i) il.sh_enu[i] = static_cast<float>(i) * 0.1f;
  for (int i = 0; i < 27; ++i) il.sh_ambient_enu[i] = static_cast<float>(i) * 0.07f;
  il.ground_albedo = {0.2, 0.21, 0.22};
  il.ground_radiance = {0.03, 0.031, 0.032};
  il.confidence = 0.8;
  il.votes = 1000;
  il.inliers = 700;
  il.age_s = 0.25;
  return il;
}

TEST(IlluminationToJson, SunPresentIsNullUntilTheEvidenceDecides) {
  Illumination il = sample();
  EXPECT_EQ(publish::illumination_to_json(il, publish::VectorFrame::Enu)["sun_present"], true);
  il.sun_present = false;
  il.sun_presence = SunPresence::Absent;
  EXPECT_EQ(publish::illumination_to_json(il, publish::VectorFrame::Enu)["sun_present"], false);
  il.sun_presence = SunPresence::Unknown;
  EXPECT_TRUE(publish::illumination_to_json(il, publish::VectorFrame::Enu)["sun_present"].is_null());
}

TEST(IlluminationToJson, CarriesEveryField) {
  const json j = publish::illumination_to_json(sample(), publish::VectorFrame::Enu);
  for (const char* key : {"valid",
                          "reason",
                          "model",
                          "frame",
                          "sun_present",
                          "sun_above_horizon",
                          "primaryLightDirection",
                          "primaryLightIntensity",
                          "sun_azimuth_deg",
                          "sun_elevation_deg",
                          "sun_radiance",
                          "sky_irradiance",
                          "sky_radiance",
                          "sky_gradient",
                          "ratio_sun_over_sky",
                          "ratio_uncertainty",
                          "shadow_intensity",
                          "sphericalHarmonicsCoefficients",
                          "sh",
                          "sh_total",
                          "sh_ambient",
                          "ground_albedo",
                          "ground_radiance",
                          "confidence",
                          "votes",
                          "inliers",
                          "stale",
                          "age_s"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["model"], "sun_uniform_sky");
  EXPECT_DOUBLE_EQ(j["primaryLightIntensity"][1].get<double>(), 582.8);
  EXPECT_DOUBLE_EQ(j["primaryLightDirection"][1].get<double>(), -0.4036);
  EXPECT_EQ(j["sphericalHarmonicsCoefficients"].size(), 27u);
  EXPECT_FLOAT_EQ(j["sphericalHarmonicsCoefficients"][5].get<float>(), 5 * 0.07f);  // the ambient SH
  EXPECT_FLOAT_EQ(j["sh_total"]["coefficients"][5].get<float>(), 0.5f);
  EXPECT_EQ(j["sh"]["frame"], "enu");
  EXPECT_EQ(j["sh"]["layout"], "rgb_interleaved");
  EXPECT_EQ(j["votes"], 1000);
}

TEST(IlluminationToJson, FramesChangeVectorsAndSh) {
  const Illumination il = sample();
  const json yup = publish::illumination_to_json(il, publish::VectorFrame::Yup);
  EXPECT_DOUBLE_EQ(yup["primaryLightDirection"][1].get<double>(), 0.6179);  // up
  EXPECT_DOUBLE_EQ(yup["primaryLightDirection"][2].get<double>(), 0.4036);  // south = -north
  EXPECT_EQ(yup["sh"]["frame"], "yup");
  const auto rotated = publish::sh_enu_to_yup(il.sh_ambient_enu);
  EXPECT_FLOAT_EQ(yup["sphericalHarmonicsCoefficients"][3 * 2].get<float>(), rotated[3 * 2]);
  EXPECT_FLOAT_EQ(yup["sh_ambient"]["coefficients"][3 * 2].get<float>(), rotated[3 * 2]);
  EXPECT_FLOAT_EQ(yup["sh_total"]["coefficients"][3 * 2].get<float>(),
                  publish::sh_enu_to_yup(il.sh_enu)[3 * 2]);
  const json cam = publish::illumination_to_json(il, publish::VectorFrame::Camera);
  EXPECT_DOUBLE_EQ(cam["primaryLightDirection"][2].get<double>(), 0.97);
  EXPECT_EQ(cam["frame"], "camera");
  EXPECT_EQ(cam["sh"]["frame"], "enu");  // SH are not available in the camera frame
}

TEST(IlluminationToJson, AmbientIsTheWebXrShAndTotalIsTheOneOfVersion10) {
  const json j = publish::illumination_to_json(sample(), publish::VectorFrame::Enu);
  EXPECT_EQ(j["sphericalHarmonicsCoefficients"], j["sh_ambient"]["coefficients"]);
  EXPECT_EQ(j["sh"], j["sh_total"]);
  EXPECT_NE(j["sh_total"]["coefficients"], j["sh_ambient"]["coefficients"]);
  EXPECT_EQ(j["sh_total"]["light"], "sun+sky+ground");
  EXPECT_EQ(j["sh_ambient"]["light"], "sky+ground");
  EXPECT_EQ(j["sh_ambient"]["quantity"], "radiance");
  EXPECT_DOUBLE_EQ(j["ground_albedo"][1].get<double>(), 0.21);
  EXPECT_DOUBLE_EQ(j["ground_radiance"][2].get<double>(), 0.032);
}

// Total - ambient, as a client reads them in the y-up frame, is the sun's delta
// E_sun_perp Y_i(s) at the y-up sun direction it is sent with.
TEST(IlluminationToJson, TotalMinusAmbientIsTheSunDeltaInTheYupFrame) {
  Illumination il = sample();
  ShEnvironment env;
  env.sun_irradiance = il.sun_irradiance;
  env.sun_enu = il.sun_direction_enu;
  env.sky_irradiance = il.sky_irradiance;
  env.ground_radiance = il.ground_radiance;
  il.sh_enu = to_float(project_environment_enu(env));
  env.sun_irradiance = {0, 0, 0};
  il.sh_ambient_enu = to_float(project_environment_enu(env));
  const json j = publish::illumination_to_json(il, publish::VectorFrame::Yup);
  const auto& d = j["primaryLightDirection"];
  const auto y =
      sh_basis(cv::normalize(cv::Vec3d(d[0].get<double>(), d[1].get<double>(), d[2].get<double>())));
  for (int i = 0; i < 9; ++i)
    for (int c = 0; c < 3; ++c) {
      const double delta = j["sh_total"]["coefficients"][3 * i + c].get<double>() -
                           j["sh_ambient"]["coefficients"][3 * i + c].get<double>();
      EXPECT_NEAR(delta, j["primaryLightIntensity"][c].get<double>() * y[i], 1e-6 * 620) << i << " " << c;
    }
}

TEST(IlluminationToJson, NonFiniteNumbersBecomeNull) {
  Illumination il = sample();
  il.sun_irradiance[0] = std::nan("");
  il.confidence = INFINITY;
  il.sh_ambient_enu[4] = -INFINITY;
  il.sun_direction_enu[2] = NAN;
  const json j = publish::illumination_to_json(il, publish::VectorFrame::Enu);
  EXPECT_TRUE(j["primaryLightIntensity"][0].is_null());
  EXPECT_FALSE(j["primaryLightIntensity"][1].is_null());
  EXPECT_TRUE(j["confidence"].is_null());
  EXPECT_TRUE(j["sphericalHarmonicsCoefficients"][4].is_null());
  EXPECT_TRUE(j["primaryLightDirection"][2].is_null());
  const std::string line = publish::to_line(j);
  EXPECT_EQ(line.find("nan"), std::string::npos);
  EXPECT_EQ(line.find("inf"), std::string::npos);
  EXPECT_FALSE(json::parse(line).is_discarded());
}

TEST(IllumMessage, HasClassIndexTimesAndLatency) {
  publish::PublishedReport r;
  r.report.illumination = sample();
  r.report.timings_ms = {{"total", 12.5}};
  r.host_time = *parse_iso8601_utc("2024-04-18T08:00:01.300Z");
  r.latency_ms = 50;
  r.processing_ms = 12.5;
  const json j = publish::illum_message(r, publish::VectorFrame::Enu);
  EXPECT_EQ(j["class"], "ILLUM");
  EXPECT_EQ(j["frame_index"], 42);
  EXPECT_EQ(j["time"], "2024-04-18T08:00:01.250Z");
  EXPECT_EQ(j["host_time"], "2024-04-18T08:00:01.300Z");
  EXPECT_DOUBLE_EQ(j["latency_ms"].get<double>(), 50);
  EXPECT_DOUBLE_EQ(j["timings_ms"]["total"].get<double>(), 12.5);
  EXPECT_FALSE(j.contains("warning"));
  r.report.warning = "left image has NaN";
  EXPECT_EQ(publish::illum_message(r, publish::VectorFrame::Enu)["warning"], "left image has NaN");
}

TEST(Messages, NoIllumStatusVersionError) {
  const json none = publish::no_illum_message(publish::VectorFrame::Yup);
  EXPECT_EQ(none["class"], "ILLUM");
  EXPECT_FALSE(none["valid"].get<bool>());
  EXPECT_TRUE(none["frame_index"].is_null());

  publish::StatusInfo s;
  s.source_state = SourceState::Replay;
  s.fps = 4;
  s.dropped_capture = 3;
  s.clients = 2;
  const json st = publish::status_message(s);
  EXPECT_EQ(st["class"], "STATUS");
  EXPECT_EQ(st["source_state"], "replay");
  EXPECT_EQ(st["dropped"]["capture"], 3);
  EXPECT_EQ(st["clients"], 2);

  const json v = publish::version_message();
  EXPECT_EQ(v["class"], "VERSION");
  EXPECT_EQ(v["proto_major"], publish::kProtoMajor);
  EXPECT_EQ(v["proto"], std::to_string(publish::kProtoMajor) + "." + std::to_string(publish::kProtoMinor));

  const json e = publish::error_message("bad \xff request");
  EXPECT_EQ(e["class"], "ERROR");
  const std::string line = publish::to_line(e);  // invalid UTF-8 is replaced, not thrown
  EXPECT_EQ(line.back(), '\n');
  EXPECT_EQ(line.find('\n'), line.size() - 1);
}

TEST(VectorFrameNames, RoundTrip) {
  for (auto f : {publish::VectorFrame::Enu, publish::VectorFrame::Yup, publish::VectorFrame::Camera})
    EXPECT_EQ(publish::parse_vector_frame(publish::to_string(f)), f);
  EXPECT_FALSE(publish::parse_vector_frame("ENU"));
}

}  // namespace
}  // namespace probeless
