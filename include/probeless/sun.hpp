// Solar position: topocentric azimuth and elevation of the sun for a site and a
// UTC instant. Implemented in src/sun/ on ERFA (see docs/sun.md).
#pragma once

#include "probeless/rig.hpp"
#include "probeless/time.hpp"

#include <opencv2/core.hpp>

#include <optional>

namespace probeless {

struct SolarOptions {
  bool refraction = true;        // apparent (refracted) elevation
  double pressure_hpa = 1010.0;  // for refraction
  double temperature_c = 10.0;   // for refraction
  std::optional<double> delta_t_s;  // TT - UT1 override; default: documented model
};

struct SolarPosition {
  double azimuth_deg = 0;            // from north, clockwise towards east, [0, 360)
  double elevation_deg = 0;          // apparent if options.refraction, else geometric
  double zenith_deg = 90;            // 90 - elevation_deg
  double elevation_geometric_deg = 0;
  cv::Vec3d direction_enu{0, 0, 1};  // unit vector towards the sun (from elevation_deg)
  bool above_horizon = false;        // elevation_deg > 0 (the sun's centre)
};

SolarPosition solar_position(const Site& site, TimePoint t, const SolarOptions& options = {});

}  // namespace probeless
