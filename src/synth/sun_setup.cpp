#include "synth/sun_setup.hpp"

#include "probeless/error.hpp"

#include "probeless/sun.hpp"

#include <cmath>
#include <numbers>

namespace probeless::synth {

namespace {

constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;

}  // namespace

cv::Vec3d direction_from_az_el(double azimuth_deg, double elevation_deg) {
  const double az = azimuth_deg * kRadiansPerDegree, el = elevation_deg * kRadiansPerDegree;
  return {std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el)};
}

double refraction_deg(double h) {
  if (h < -1.0) return 0.0;
  const double arcmin = 1.0 / std::tan((h + 7.31 / (h + 4.4)) * kRadiansPerDegree);
  return arcmin / 60.0;
}

SunSetup resolve_sun(const SynthConfig& config) {
  SunSetup sun;
  if (config.sun_azimuth_deg && config.sun_elevation_deg) {
    sun.azimuth_deg = std::fmod(std::fmod(*config.sun_azimuth_deg, 360.0) + 360.0, 360.0);
    sun.elevation_deg = *config.sun_elevation_deg;
    sun.elevation_geometric_deg = sun.elevation_deg - refraction_deg(sun.elevation_deg);
    sun.ephemeris =
        "given (--sun-azimuth/--sun-elevation, apparent); geometric elevation by Bennett refraction";
  } else if (config.sun_azimuth_deg || config.sun_elevation_deg) {
    throw InputError("synth", 0, "sun_azimuth_deg and sun_elevation_deg must be given together");
  } else {
    const SolarPosition p = solar_position(config.site, config.t_first);
    sun.azimuth_deg = p.azimuth_deg;
    sun.elevation_deg = p.elevation_deg;
    sun.elevation_geometric_deg = p.elevation_geometric_deg;
    sun.ephemeris = "probeless solar_position() (ERFA), apparent topocentric position at t_first_frame";
  }
  sun.direction_enu = direction_from_az_el(sun.azimuth_deg, sun.elevation_deg);
  sun.present = config.sun && sun.elevation_deg > 0;
  return sun;
}

}  // namespace probeless::synth
