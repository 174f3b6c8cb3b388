#include "probeless/error.hpp"
#include "probeless/synth.hpp"

#include <gtest/gtest.h>

using namespace probeless;

TEST(SynthOptions, ParsesFrameFactor) {
  const FrameFactor f = parse_frame_factor("7:0.5", "--cloud");
  EXPECT_EQ(f.frame, 7);
  EXPECT_EQ(f.factor, 0.5);
  for (const char* bad : {"7", "x:1", "-1:2", "3:", "3:abc", "3:1x", "3:nan", "3:-1", ""})
    EXPECT_THROW(parse_frame_factor(bad, "--cloud"), InputError) << bad;
  try {
    parse_frame_factor("3:abc", "--exposure-step");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--exposure-step"), std::string::npos);
  }
}

TEST(SynthOptions, ParsesRgb) {
  EXPECT_EQ(parse_rgb("1,2.5,3e2", "--sky-radiance"), cv::Vec3d(1, 2.5, 300));
  for (const char* bad : {"1,2", "1,2,3,4", "1,,3", "a,b,c", "1,2,inf", "1,-2,3"})
    EXPECT_THROW(parse_rgb(bad, "--sky-radiance"), InputError) << bad;
}

TEST(SynthOptions, ValidatesConfig) {
  EXPECT_NO_THROW(validate_synth_config(SynthConfig{}));
  auto bad = [](auto change) {
    SynthConfig c;
    change(c);
    EXPECT_THROW(validate_synth_config(c), InputError);
  };
  bad([](SynthConfig& c) { c.width = 0; });
  bad([](SynthConfig& c) { c.frames = 0; });
  bad([](SynthConfig& c) { c.interval_s = NAN; });
  bad([](SynthConfig& c) { c.site.latitude_deg = 91; });
  bad([](SynthConfig& c) { c.sun_irradiance_rgb[1] = -1; });
  bad([](SynthConfig& c) { c.sky_radiance_rgb = {0, 0, 0}; });
  bad([](SynthConfig& c) { c.noise_sigma_dn = INFINITY; });
  bad([](SynthConfig& c) { c.clouds = {{14, 0.5}}; });
  bad([](SynthConfig& c) { c.exposure_steps = {{2, 0.0}}; });
  bad([](SynthConfig& c) { c.pitch_down_deg = 95; });
  bad([](SynthConfig& c) { c.sun_elevation_deg = NAN; });
  bad([](SynthConfig& c) { c.sky_horizon = -0.1; });
  bad([](SynthConfig& c) { c.sky_circumsolar = NAN; });
  bad([](SynthConfig& c) { c.sky_circumsolar_power = 0.5; });
  SynthConfig shaped;
  shaped.sky_horizon = 0.6;
  shaped.sky_circumsolar = 1.8;
  EXPECT_NO_THROW(validate_synth_config(shaped));
}
