// The sun of a synthetic recording: its position (given, or from the site and
// the first frame's time via solar_position()) and whether it shines.
#pragma once

#include "probeless/synth.hpp"

#include <string>

namespace probeless::synth {

struct SunSetup {
  bool present = true;  // sun on (not --no-sun) and its centre above the horizon
  double azimuth_deg = 0;
  double elevation_deg = 0;            // apparent (refracted)
  double elevation_geometric_deg = 0;  // without refraction
  cv::Vec3d direction_enu{0, 0, 1};    // unit, towards the sun, from the apparent position
  std::string ephemeris;               // how the position was obtained
};

// Unit vector towards (azimuth from North clockwise, elevation) in ENU.
cv::Vec3d direction_from_az_el(double azimuth_deg, double elevation_deg);

// Atmospheric refraction for an apparent elevation (deg), Bennett (1982),
// scaled to 1010 hPa and 10 C: R = cot(h + 7.31/(h + 4.4)) arcmin.
double refraction_deg(double apparent_elevation_deg);

// Throws InputError when neither an override nor solar_position() is available.
SunSetup resolve_sun(const SynthConfig& config);

}  // namespace probeless::synth
