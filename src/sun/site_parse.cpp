// Position strings -> WGS84 latitude/longitude, on GeographicLib (DMS, UTMUPS, MGRS).
#include "probeless/site.hpp"

#include <GeographicLib/DMS.hpp>
#include <GeographicLib/MGRS.hpp>
#include <GeographicLib/Math.hpp>
#include <GeographicLib/UTMUPS.hpp>

#include <cctype>
#include <cmath>
#include <regex>
#include <stdexcept>
#include <string>

namespace probeless {
namespace {

using GeographicLib::DMS;

[[noreturn]] void fail(std::string_view text, const std::string& why) {
  throw std::invalid_argument("cannot read position \"" + std::string(text) + "\": " + why +
                              " (expected decimal degrees \"57.0488, 9.9216\", DMS \"57°02'55.7\\\"N "
                              "9°55'12\\\"E\", UTM \"32V 552340 6322175\" or MGRS \"32VNJ5234022175\")");
}

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return std::string(s.substr(b, e - b + 1));
}

// Pasted DMS often has spaces inside one angle ("57° 02' 55.7\" N"); join them
// so that whitespace only separates latitude from longitude.
std::string join_dms_parts(const std::string& s) {
  static const std::regex inner_space(R"(([°'"′″’”])\s+(?=[0-9.]))");
  static const std::regex before_symbol(R"(\s+(?=[°'"′″’”]))");
  static const std::regex before_hemisphere(R"(([0-9.°'"′″’”])\s+([NSEWnsew])(?=\s|,|$))");
  static const std::regex after_hemisphere(R"((^|\s|,)([NSEWnsew])\s+(?=[0-9.]))");
  std::string out = std::regex_replace(s, inner_space, "$1");
  out = std::regex_replace(out, before_symbol, "");
  // Hemisphere letters either all lead ("N 57 E 9") or all trail ("57 N 9 E").
  const bool leading =
      !out.empty() && std::string_view("NSEWnsew").find(out.front()) != std::string_view::npos;
  return std::regex_replace(out, leading ? after_hemisphere : before_hemisphere, "$1$2");
}

LatLon checked(double lat, double lon, std::string_view text) {
  if (!std::isfinite(lat) || !std::isfinite(lon)) fail(text, "not a finite number");
  if (std::abs(lat) > 90.0) fail(text, "latitude " + std::to_string(lat) + " is beyond +-90 deg");
  if (std::abs(lon) > 540.0) fail(text, "longitude " + std::to_string(lon) + " is beyond +-540 deg");
  return {lat, GeographicLib::Math::AngNormalize(lon)};
}

LatLon decode_pair(const std::string& a, const std::string& b, std::string_view text) {
  double lat = 0, lon = 0;
  try {
    DMS::DecodeLatLon(a, b, lat, lon, false);
  } catch (const std::exception& e) {
    fail(text, e.what());
  }
  return checked(lat, lon, text);
}

// MGRS latitude bands C..M are south of the equator, N..X north. "S" is both a
// band (32-40 N) and GeographicLib's "south": taken as the band when the
// latitude falls in it, else as the southern hemisphere.
std::optional<LatLon> try_utm(const std::string& s, std::string_view text) {
  static const std::regex utm(R"(^(\d{1,2})\s*([A-Za-z])\s+([0-9]+(?:\.[0-9]*)?)(?:\s*m)?(?:\s*[Ee])?\s+)"
                              R"(([0-9]+(?:\.[0-9]*)?)(?:\s*m)?(?:\s*[Nn])?$)");
  std::smatch m;
  if (!std::regex_match(s, m, utm)) return std::nullopt;
  const int zone = std::stoi(m[1]);
  const char band = static_cast<char>(std::toupper(static_cast<unsigned char>(m[2].str()[0])));
  const double easting = std::stod(m[3]), northing = std::stod(m[4]);
  if (zone < 1 || zone > 60) fail(text, "UTM zone " + m[1].str() + " is not in 1..60");
  if (band < 'C' || band > 'X' || band == 'I' || band == 'O')
    fail(text, std::string("'") + m[2].str() + "' is not a UTM latitude band (C-X) or hemisphere (n/s)");
  auto reverse = [&](bool north) {
    double lat = 0, lon = 0;
    try {
      GeographicLib::UTMUPS::Reverse(zone, north, easting, northing, lat, lon);
    } catch (const std::exception& e) {
      fail(text, e.what());
    }
    return checked(lat, lon, text);
  };
  if (band == 'S') {
    const LatLon as_band = reverse(true);
    if (as_band.latitude_deg >= 31.5 && as_band.latitude_deg <= 40.5) return as_band;
    return reverse(false);
  }
  return reverse(band >= 'N');
}

std::optional<LatLon> try_mgrs(const std::string& s, std::string_view text) {
  std::string compact;
  for (char c : s)
    if (!std::isspace(static_cast<unsigned char>(c))) compact += c;
  static const std::regex mgrs(R"(^(\d{1,2}[C-HJ-NP-Xc-hj-np-x]|[ABYZabyz])[A-HJ-NP-Za-hj-np-z]{2}(\d\d)*$)");
  if (!std::regex_match(compact, mgrs)) return std::nullopt;
  int zone = 0, prec = 0;
  bool north = true;
  double x = 0, y = 0, lat = 0, lon = 0;
  try {
    GeographicLib::MGRS::Reverse(compact, zone, north, x, y, prec, true);
    GeographicLib::UTMUPS::Reverse(zone, north, x, y, lat, lon);
  } catch (const std::exception& e) {
    fail(text, e.what());
  }
  return checked(lat, lon, text);
}

double decode_one(std::string_view text, DMS::flag want, const char* name) {
  const std::string s = join_dms_parts(trim(text));
  if (s.empty()) fail(text, std::string("empty ") + name);
  DMS::flag ind = DMS::NONE;
  double v = 0;
  try {
    v = DMS::Decode(s, ind);
  } catch (const std::exception& e) {
    fail(text, e.what());
  }
  if (ind != DMS::NONE && ind != want)
    fail(text, std::string("the hemisphere letter says this is not a ") + name);
  return v;
}

}  // namespace

LatLon parse_position(std::string_view text) {
  const std::string s = join_dms_parts(trim(text));
  if (s.empty()) fail(text, "empty");
  if (const auto comma = s.find(','); comma != std::string::npos) {
    if (s.find(',', comma + 1) != std::string::npos) fail(text, "more than one comma");
    return decode_pair(trim(s.substr(0, comma)), trim(s.substr(comma + 1)), text);
  }
  if (auto p = try_utm(s, text)) return *p;
  if (auto p = try_mgrs(s, text)) return *p;
  static const std::regex two_tokens(R"(^(\S+)\s+(\S+)$)");
  std::smatch m;
  if (std::regex_match(s, m, two_tokens)) return decode_pair(m[1], m[2], text);
  fail(text, "not a latitude/longitude pair, UTM or MGRS");
}

LatLon parse_latitude_longitude(std::string_view latitude, std::string_view longitude) {
  if (trim(longitude).empty()) return parse_position(latitude);
  const double lat = decode_one(latitude, DMS::LATITUDE, "latitude");
  const double lon = decode_one(longitude, DMS::LONGITUDE, "longitude");
  return checked(lat, lon, std::string(latitude) + " / " + std::string(longitude));
}

}  // namespace probeless
