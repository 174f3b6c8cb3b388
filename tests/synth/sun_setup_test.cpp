#include "synth/sun_setup.hpp"
#include "probeless/error.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace probeless;
using namespace probeless::synth;

TEST(SunSetup, DirectionFromAzimuthElevation) {
  const cv::Vec3d east = direction_from_az_el(90, 0);
  EXPECT_NEAR(east[0], 1.0, 1e-12);
  const cv::Vec3d d = direction_from_az_el(120.8858, 38.1659);
  // The courtyard demo's sun_direction_enu for this position.
  EXPECT_NEAR(d[0], 0.674732, 2e-5);
  EXPECT_NEAR(d[1], -0.403592, 2e-5);
  EXPECT_NEAR(d[2], 0.61794, 2e-5);
}

TEST(SunSetup, RefractionIsBennetts) {
  EXPECT_NEAR(refraction_deg(0.0) * 60, 34.5, 0.5);  // about 34.5' at the horizon
  EXPECT_NEAR(refraction_deg(45.0) * 60, 1.0, 0.05);
  EXPECT_NEAR(refraction_deg(90.0) * 60, 0.0, 0.01);
}

TEST(SunSetup, OverridesAreUsedAsGiven) {
  SynthConfig c;
  c.sun_azimuth_deg = -30;
  c.sun_elevation_deg = 40;
  const SunSetup s = resolve_sun(c);
  EXPECT_DOUBLE_EQ(s.azimuth_deg, 330);
  EXPECT_DOUBLE_EQ(s.elevation_deg, 40);
  EXPECT_LT(s.elevation_geometric_deg, 40);
  EXPECT_GT(s.elevation_geometric_deg, 39.97);
  EXPECT_TRUE(s.present);
  c.sun = false;
  EXPECT_FALSE(resolve_sun(c).present);
  c.sun = true;
  c.sun_elevation_deg = -2;
  EXPECT_FALSE(resolve_sun(c).present) << "below the horizon";
  c.sun_elevation_deg.reset();
  EXPECT_THROW(resolve_sun(c), InputError);
}

TEST(SunSetup, ComputedPositionMatchesTheDemoEphemeris) {
  // The courtyard demo's site and time; its truth comes from PyEphem.
  const SunSetup s = resolve_sun(SynthConfig{});
  EXPECT_NEAR(s.azimuth_deg, 120.8858, 0.02);
  EXPECT_NEAR(s.elevation_deg, 38.1659, 0.02);
  EXPECT_NEAR(s.elevation_geometric_deg, 38.1457, 0.02);
}
