// Solar position: topocentric azimuth and elevation of the sun for a site and a
// UTC instant. Implemented in src/sun/ on ERFA (see docs/sun.md).
//
// Frames and units: azimuth in degrees from true north, clockwise towards east,
// [0, 360); elevation in degrees above the horizon plane of the WGS84 ellipsoid
// normal at the site; direction_enu is the unit vector towards the sun in the
// local East-North-Up frame (x East, y North, z Up).
//
// Time scales: UTC is converted to TT with ERFA's leap-second table (from 1960;
// before 1960 the input is taken as UT1, there being no UTC). UT1 = TT - Delta T,
// with Delta T from delta_t_model_s() unless SolarOptions::delta_t_s is given.
#pragma once

#include "probeless/rig.hpp"
#include "probeless/time.hpp"

#include <opencv2/core.hpp>

#include <optional>

namespace probeless {

struct SolarOptions {
  bool refraction = true;           // apparent (refracted) elevation
  double pressure_hpa = 1010.0;     // for refraction
  double temperature_c = 10.0;      // for refraction
  std::optional<double> delta_t_s;  // TT - UT1 override; default: documented model
};

struct SolarPosition {
  double azimuth_deg = 0;    // from north, clockwise towards east, [0, 360)
  double elevation_deg = 0;  // apparent if options.refraction, else geometric
  double zenith_deg = 90;    // 90 - elevation_deg
  double elevation_geometric_deg = 0;
  cv::Vec3d direction_enu{0, 0, 1};  // unit vector towards the sun (from elevation_deg)
  bool above_horizon = false;        // elevation_deg > 0 (the sun's centre)
};

// Throws std::invalid_argument for a non-finite or out-of-range site (latitude
// outside [-90, 90], longitude outside [-540, 540], |height| > 100 km), for
// non-finite options, or pressure < 0 / temperature outside (-100, 100) deg C.
SolarPosition solar_position(const Site& site, TimePoint t, const SolarOptions& options = {});

// Delta T = TT - UT1 in seconds for a decimal year (e.g. 2016.5):
//   1962.0 ... 2022.5  observed, IERS EOP C04 (table, linear interpolation);
//   2022.5 ... 2026.0  held at the last observed value;
//   2026.0 ... 2050.0  linear blend into Espenak-Meeus' 2050 value;
//   otherwise          Espenak & Meeus (2006) polynomials, NASA "Five Millennium
//                      Canon of Solar Eclipses" (valid -1999 ... +3000).
// Non-finite input gives NaN.
double delta_t_model_s(double decimal_year);

// The decimal year of a UTC instant (2000.0 = 2000-01-01T00:00:00Z), for
// delta_t_model_s. Years are divided by their own length (365 or 366 days).
double decimal_year(TimePoint t);

// Atmospheric refraction in degrees to add to a geometric elevation (NREL SPA,
// Reda & Andreas 2008, eq. 42, after Bennett 1982):
//   R = (P / 1010) * (283 / (273 + T)) * 1.02 / (60 * tan(e + 10.3 / (e + 5.11)))
// with e, R in degrees, P in hPa, T in deg C. Zero when the sun is entirely
// below the apparent horizon, e < -(0.26667 + 0.5667) deg (SPA's rule), and for
// non-finite input.
double refraction_deg(double geometric_elevation_deg, double pressure_hpa, double temperature_c);

// Unit vector in ENU for an azimuth (from north, clockwise) and elevation, degrees.
cv::Vec3d enu_from_azimuth_elevation(double azimuth_deg, double elevation_deg);

}  // namespace probeless
