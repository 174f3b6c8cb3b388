// Position strings: decimal, DMS, UTM, MGRS, and clear errors for the rest.
#include "probeless/site.hpp"

#include <gtest/gtest.h>

namespace probeless {
namespace {

// Aalborg: 57°02'55.7"N 9°55'12.0"E = 57.048806, 9.920000.
constexpr double kLat = 57.0 + 2.0 / 60 + 55.7 / 3600;
constexpr double kLon = 9.0 + 55.0 / 60 + 12.0 / 3600;

void expect_position(const LatLon& p, double lat, double lon, double tol, const char* what) {
  EXPECT_NEAR(p.latitude_deg, lat, tol) << what;
  EXPECT_NEAR(p.longitude_deg, lon, tol) << what;
}

TEST(ParsePosition, DecimalDegrees) {
  expect_position(parse_position("57.048806, 9.92"), 57.048806, 9.92, 1e-9, "comma");
  expect_position(parse_position("  -33.8568 151.2153 "), -33.8568, 151.2153, 1e-9, "space");
  expect_position(parse_position("33.8568S, 151.2153E"), -33.8568, 151.2153, 1e-9, "letters");
  expect_position(parse_position("10, 190"), 10, -170, 1e-9, "longitude wraps");
}

TEST(ParsePosition, DegreesMinutesSeconds) {
  expect_position(parse_position("57°02'55.7\"N 9°55'12.0\"E"), kLat, kLon, 1e-9, "map paste");
  expect_position(parse_position("57° 02' 55.7\" N, 9° 55' 12.0\" E"), kLat, kLon, 1e-9, "spaced");
  expect_position(parse_position("9°55'12\"E 57°02'55.7\"N"), kLat, kLon, 1e-9, "longitude first");
  expect_position(parse_position("57d02'55.7\"N 9d55'12\"E"), kLat, kLon, 1e-9, "d for degrees");
  expect_position(parse_position("N 57°02.928' E 9°55.2'"), kLat, kLon, 1e-5, "GPS unit style");
}

TEST(ParsePosition, Utm) {
  // Checked against GeographicLib's GeoConvert: 32n 552340 6322175 -> 57.0400529 9.8625340.
  expect_position(parse_position("32V 552340 6322175"), 57.0400529, 9.8625340, 1e-5, "band letter");
  expect_position(parse_position("32n 552340 6322175"), 57.0400529, 9.8625340, 1e-5, "hemisphere");
  expect_position(parse_position("32V 552340mE 6322175mN"), 57.0400529, 9.8625340, 1e-5, "units");
  // Sydney in 56H; "56s" is read as the southern hemisphere since band S is 32-40 N.
  const LatLon h = parse_position("56H 334786 6252080");
  EXPECT_LT(h.latitude_deg, -33);
  expect_position(parse_position("56s 334786 6252080"), h.latitude_deg, h.longitude_deg, 1e-9, "s = south");
  // Band S proper: Los Angeles, 11S 384000 3770000 is about 34.07 N.
  EXPECT_NEAR(parse_position("11S 384000 3770000").latitude_deg, 34.07, 0.05);
}

TEST(ParsePosition, Mgrs) {
  const LatLon utm = parse_position("32V 552340 6322175");
  expect_position(parse_position("32VNJ5234022175"), utm.latitude_deg, utm.longitude_deg, 1e-4, "compact");
  expect_position(parse_position("32V NJ 52340 22175"), utm.latitude_deg, utm.longitude_deg, 1e-4, "spaced");
}

TEST(ParsePosition, RejectsAnythingElseWithTheText) {
  for (const char* bad : {"", "hello", "57.0", "91, 10", "1, 2, 3", "32V 552340", "61X 500000 6000000",
                          "57.0 nan", "57°02'99\"N 9E"}) {
    try {
      parse_position(bad);
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("\"") + bad + "\""), std::string::npos) << e.what();
    }
  }
}

TEST(ParseLatitudeLongitude, SeparateStrings) {
  expect_position(parse_latitude_longitude("57°02'55.7\"N", "9°55'12.0\"E"), kLat, kLon, 1e-9, "dms");
  expect_position(parse_latitude_longitude("-12.5", "-77.25"), -12.5, -77.25, 1e-12, "decimal");
  expect_position(parse_latitude_longitude("32V 552340 6322175", ""), 57.0400529, 9.8625340, 1e-5, "whole");
  EXPECT_THROW(parse_latitude_longitude("9°55'E", "57°N"), std::invalid_argument);
  EXPECT_THROW(parse_latitude_longitude("95", "10"), std::invalid_argument);
  EXPECT_THROW(parse_latitude_longitude("abc", "10"), std::invalid_argument);
}

}  // namespace
}  // namespace probeless
