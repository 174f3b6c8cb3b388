#include "synth/truth_writer.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace probeless;
using namespace probeless::synth;

TEST(Truth, DiffLagIsHalfASecond) {
  EXPECT_EQ(diff_lag_frames(0.25), 2);
  EXPECT_EQ(diff_lag_frames(0.1), 5);
  EXPECT_EQ(diff_lag_frames(2.0), 1);
}

TEST(Truth, DepthAndNormalEncodings) {
  cv::Mat depth(1, 4, CV_32F);
  depth.at<float>(0, 0) = 5.2346f;
  depth.at<float>(0, 1) = NAN;
  depth.at<float>(0, 2) = 100.0f;
  depth.at<float>(0, 3) = 0.0001f;
  const cv::Mat d = encode_depth_mm(depth);
  ASSERT_EQ(d.type(), CV_16U);
  EXPECT_EQ(d.at<std::uint16_t>(0, 0), 5235);
  EXPECT_EQ(d.at<std::uint16_t>(0, 1), 0);
  EXPECT_EQ(d.at<std::uint16_t>(0, 2), 65535);
  EXPECT_EQ(d.at<std::uint16_t>(0, 3), 1) << "a surface never encodes as sky";

  cv::Mat n(1, 2, CV_32FC3);
  n.at<cv::Vec3f>(0, 0) = {0, 0, 1};
  n.at<cv::Vec3f>(0, 1) = {NAN, NAN, NAN};
  const cv::Mat e = encode_normals(n);
  ASSERT_EQ(e.type(), CV_16UC3);
  EXPECT_EQ(e.at<cv::Vec3w>(0, 0), (cv::Vec3w(32768, 32768, 65535)));
  EXPECT_EQ(e.at<cv::Vec3w>(0, 1), (cv::Vec3w(0, 0, 0)));
}

TEST(Truth, JsonCarriesTheLightsAndOptionalBlocks) {
  SynthConfig c;
  c.frames = 4;
  c.clouds = {{2, 0.5}};
  c.pan_tilt = true;
  TruthSummary t;
  t.config = &c;
  t.sun.present = true;
  t.sun.direction_enu = {0, 0.6, 0.8};
  t.scene = build_scene(c);
  t.exposure_factors = {1, 1, 1, 1};
  t.sun_factors = {1, 1, 0.5, 0.5};
  t.R_world_from_camera.assign(4, cv::Matx33d::eye());
  t.pan_tilt.assign(4, PanTilt{});
  const auto j = truth_json(t);
  EXPECT_TRUE(j["sun_present"].get<bool>());
  const double pi = std::acos(-1.0);
  EXPECT_NEAR(j["E_sky_horizontal_rgb"][0].get<double>(), pi * c.sky_radiance_rgb[0], 1e-9);
  EXPECT_NEAR(j["ratio_sun_over_sky_rgb"][2].get<double>(),
              c.sun_irradiance_rgb[2] / (pi * c.sky_radiance_rgb[2]), 1e-9);
  EXPECT_NEAR(j["E_sun_horizontal_rgb"][1].get<double>(), 0.8 * c.sun_irradiance_rgb[1], 1e-9);
  // A shaped sky: the horizontal sky irradiance and the ratio carry its factor.
  TruthSummary shaped = t;
  shaped.sky_horizontal = 1.6;
  const auto js = truth_json(shaped);
  EXPECT_NEAR(js["E_sky_horizontal_rgb"][0].get<double>(), 1.6 * pi * c.sky_radiance_rgb[0], 1e-9);
  EXPECT_NEAR(js["ratio_sun_over_sky_rgb"][2].get<double>(),
              c.sun_irradiance_rgb[2] / (1.6 * pi * c.sky_radiance_rgb[2]), 1e-9);
  EXPECT_NEAR(js["per_frame"][0]["ratio_sun_over_sky_rgb"][2].get<double>(),
              c.sun_irradiance_rgb[2] / (1.6 * pi * c.sky_radiance_rgb[2]), 1e-9);
  EXPECT_EQ(js["sky_shape"]["horizontal_factor"].get<double>(), 1.6);
  ASSERT_EQ(j["per_frame"].size(), 4u);
  EXPECT_NEAR(j["per_frame"][3]["E_sun_perp_rgb"][0].get<double>(), 0.5 * c.sun_irradiance_rgb[0], 1e-9);
  ASSERT_EQ(j["camera_R_world_from_camera_per_frame"].size(), 4u);
  EXPECT_EQ(j["camera_R_world_from_camera_per_frame"][0].size(), 9u);
  EXPECT_EQ(j["renderer"]["program"], "probeless synth");
  for (const char* key :
       {"sun_azimuth_deg", "sun_elevation_deg", "sun_elevation_geometric_deg", "sun_direction_enu",
        "L_sky_rgb", "exposure", "noise", "diff_lag_frames", "wet_patches", "t_first_frame", "frame_count",
        "frame_interval_s", "scene", "occluder", "camera_left"})
    EXPECT_TRUE(j.contains(key)) << key;

  t.sun.present = false;
  c.clouds.clear();
  c.pan_tilt = false;
  const auto k = truth_json(t);
  EXPECT_EQ(k["E_sun_perp_rgb"][0].get<double>(), 0.0);
  EXPECT_TRUE(k["per_frame"].is_null());
  EXPECT_FALSE(k.contains("camera_R_world_from_camera_per_frame"));
}
