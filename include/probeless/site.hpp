// Site input: latitude/longitude from the strings people paste from maps and
// GPS units, and the rig's north reference (true north, or magnetic north with
// a declination given or computed from a GeographicLib magnetic model).
#pragma once

#include "probeless/rig.hpp"
#include "probeless/time.hpp"

#include <optional>
#include <string>
#include <string_view>

namespace probeless {

struct LatLon {
  double latitude_deg = 0;   // WGS84, north positive, [-90, 90]
  double longitude_deg = 0;  // east positive, [-180, 180)
};

// Parses one position string. Accepted forms (GeographicLib GeoCoords/DMS/UTMUPS/MGRS):
//   "57.0488, 9.9216"  "57.0488 9.9216"  "-33.86 151.21"            decimal degrees
//   "57°02'55.7\"N 9°55'12.0\"E"  "57d02m55.7sN, 9d55m12sE"       DMS, hemisphere letters
//   "32V 552340 6322175"   "32n 552340 6322175"                     UTM: zone + band letter
//                                                                   (C-M south, N-X north) or n/s
//   "32VNJ5234022175"   "32V NJ 52340 22175"                        MGRS (square centre)
// A pair without hemisphere letters is latitude first. Anything else throws
// std::invalid_argument quoting the text.
LatLon parse_position(std::string_view text);

// Parses a latitude and a longitude given separately (e.g. --lat and --lon):
// each a decimal number or a DMS string; a hemisphere letter in either may say
// which is which ("9°55'E" passed as latitude is an error). When `longitude`
// is empty, `latitude` holds the whole position and parse_position is used.
LatLon parse_latitude_longitude(std::string_view latitude, std::string_view longitude);

// What the rig's zero azimuth (pan = 0, level, looking along the base pose) is
// aligned to.
struct NorthReference {
  enum class Kind { True, Magnetic };
  Kind kind = Kind::True;
  // Magnetic declination, degrees east of true north (config key
  // site.magnetic_declination_deg). When absent for Kind::Magnetic, it is
  // computed with GeographicLib's MagneticModel `magnetic_model` from
  // `magnetic_model_dir` (empty: GeographicLib's default data directory).
  std::optional<double> magnetic_declination_deg;
  std::string magnetic_model = "wmm2020";
  std::string magnetic_model_dir;
};

// The magnetic declination at a site and time (degrees east) from a
// GeographicLib magnetic model. Throws std::invalid_argument naming the model,
// the directory searched and the config key site.magnetic_declination_deg when
// the model data is not installed.
double magnetic_declination_deg(const Site& site, TimePoint t, const std::string& model,
                                const std::string& model_dir = {});

// The azimuth offset (degrees, clockwise from true north seen from above) of
// the rig's zero direction: 0 for true north, the declination for magnetic
// north. A rig direction with azimuth a in rig terms has true azimuth
// a + north_offset_deg(...); pose_at() applies it as a rotation about Up.
double north_offset_deg(const NorthReference& north, const Site& site, TimePoint t);

}  // namespace probeless
