// North reference: the azimuth of the rig's zero direction from true north.
#include "probeless/site.hpp"
#include "probeless/sun.hpp"

#include <GeographicLib/MagneticModel.hpp>

#include <cmath>
#include <stdexcept>

namespace probeless {

double magnetic_declination_deg(const Site& site, TimePoint t, const std::string& model,
                                const std::string& model_dir) {
  const std::string dir = model_dir.empty() ? GeographicLib::MagneticModel::DefaultMagneticPath() : model_dir;
  try {
    const GeographicLib::MagneticModel field(model, dir);
    double bx = 0, by = 0, bz = 0, h = 0, f = 0, declination = 0, inclination = 0;
    field(decimal_year(t), site.latitude_deg, site.longitude_deg, site.height_m, bx, by, bz);
    GeographicLib::MagneticModel::FieldComponents(bx, by, bz, h, f, declination, inclination);
    if (!std::isfinite(declination)) throw std::invalid_argument("declination is not finite here");
    return declination;
  } catch (const GeographicLib::GeographicErr& e) {
    throw std::invalid_argument("magnetic model \"" + model + "\" is not installed in " + dir + " (" +
                                e.what() + "): install it with geographiclib-get-magnetic " + model +
                                ", or set site.magnetic_declination_deg to the declination in degrees east");
  }
}

double north_offset_deg(const NorthReference& north, const Site& site, TimePoint t) {
  if (north.kind == NorthReference::Kind::True) return 0.0;
  if (north.magnetic_declination_deg) {
    const double d = *north.magnetic_declination_deg;
    if (!std::isfinite(d) || std::abs(d) > 180.0)
      throw std::invalid_argument("site.magnetic_declination_deg = " + std::to_string(d) +
                                  " is not a finite angle within +-180 deg");
    return d;
  }
  return magnetic_declination_deg(site, t, north.magnetic_model, north.magnetic_model_dir);
}

}  // namespace probeless
