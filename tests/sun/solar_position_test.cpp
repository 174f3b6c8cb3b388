// Solar position against NREL SPA's published example, an independent fixture
// (astropy, cross-checked with PyEphem: tests/sun/make_fixture.py) and extremes.
#include "probeless/sun.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "build_paths.hpp"

namespace probeless {
namespace {

TimePoint at(const char* iso) {
  const auto t = parse_iso8601_utc(iso);
  EXPECT_TRUE(t.has_value()) << iso;
  return t.value_or(TimePoint{});
}

double angle_deg(const cv::Vec3d& a, const cv::Vec3d& b) {
  return std::atan2(cv::norm(a.cross(b)), a.dot(b)) * 180.0 / M_PI;
}

// NREL SPA (Reda & Andreas 2008), table A4.1: 2003-10-17 12:30:30 at UTC-7.
// SPA takes the clock time as UT1 (delta UT1 = 0) with Delta T = 67 s for the
// sun's ephemeris. With TT fixed by the leap-second table (TAI - UTC = 32 s),
// UT1 = UTC corresponds to Delta T = 32 + 32.184 s; the remaining 2.8 s in TT
// move the sun by 1e-5 deg.
TEST(SolarPosition, MatchesNrelSpaExample) {
  const Site golden{39.742476, -105.1786, 1830.14};
  SolarOptions o;
  o.pressure_hpa = 820;
  o.temperature_c = 11;
  o.delta_t_s = 32.0 + 32.184;
  const SolarPosition p = solar_position(golden, at("2003-10-17T19:30:30Z"), o);
  EXPECT_NEAR(p.zenith_deg, 50.111622, 0.001);
  EXPECT_NEAR(p.azimuth_deg, 194.340241, 0.001);
  EXPECT_NEAR(p.elevation_deg + p.zenith_deg, 90.0, 1e-12);
  EXPECT_TRUE(p.above_horizon);
  EXPECT_NEAR(cv::norm(p.direction_enu), 1.0, 1e-12);
  EXPECT_LT(angle_deg(p.direction_enu, enu_from_azimuth_elevation(194.340241, 90 - 50.111622)), 0.001);
}

TEST(SolarPosition, RefractionOnlyChangesElevation) {
  const Site site{39.742476, -105.1786, 1830.14};
  const TimePoint t = at("2003-10-17T19:30:30Z");
  SolarOptions geometric;
  geometric.refraction = false;
  const SolarPosition g = solar_position(site, t, geometric);
  const SolarPosition a = solar_position(site, t);
  EXPECT_DOUBLE_EQ(g.azimuth_deg, a.azimuth_deg);
  EXPECT_DOUBLE_EQ(g.elevation_deg, g.elevation_geometric_deg);
  EXPECT_DOUBLE_EQ(a.elevation_geometric_deg, g.elevation_geometric_deg);
  EXPECT_NEAR(a.elevation_deg - g.elevation_deg, refraction_deg(g.elevation_deg, 1010, 10), 1e-12);
  EXPECT_GT(a.elevation_deg, g.elevation_deg);
}

struct FixtureRow {
  std::string time;
  Site site;
  double delta_t_s, azimuth_deg, elevation_deg;
};

std::vector<FixtureRow> read_fixture() {
  std::ifstream in(probeless::test::source_dir() / "tests" / "sun" / "solar_fixture.csv");
  std::vector<FixtureRow> rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    FixtureRow r;
    std::string f[7];
    for (auto& field : f) std::getline(ss, field, ',');
    r.time = f[0];
    r.site = {std::stod(f[1]), std::stod(f[2]), std::stod(f[3])};
    r.delta_t_s = std::stod(f[4]);
    r.azimuth_deg = std::stod(f[5]);
    r.elevation_deg = std::stod(f[6]);
    rows.push_back(r);
  }
  return rows;
}

TEST(SolarPosition, AgreesWithAstropyOverTheGlobeAnd1950To2030) {
  const auto rows = read_fixture();
  ASSERT_GE(rows.size(), 1000u);
  double worst_direction = 0, worst_elevation = 0;
  for (const auto& r : rows) {
    SolarOptions o;
    o.refraction = false;
    o.delta_t_s = r.delta_t_s;
    const SolarPosition p = solar_position(r.site, at(r.time.c_str()), o);
    const double d = angle_deg(p.direction_enu, enu_from_azimuth_elevation(r.azimuth_deg, r.elevation_deg));
    worst_direction = std::max(worst_direction, d);
    worst_elevation = std::max(worst_elevation, std::abs(p.elevation_deg - r.elevation_deg));
    EXPECT_LT(d, 0.003) << r.time << " at " << r.site.latitude_deg << ", " << r.site.longitude_deg;
    EXPECT_EQ(p.above_horizon, r.elevation_deg > 0) << r.time;
  }
  RecordProperty("worst_direction_deg", std::to_string(worst_direction));
  std::cout << "fixture: " << rows.size() << " rows, worst direction " << worst_direction
            << " deg, worst elevation " << worst_elevation << " deg\n";
}

TEST(SolarPosition, NightIsReportedNotAnError) {
  // Copenhagen at local midnight in winter.
  const SolarPosition p = solar_position({55.68, 12.57, 10}, at("2021-12-21T23:00:00Z"));
  EXPECT_FALSE(p.above_horizon);
  EXPECT_LT(p.elevation_deg, -50);
  EXPECT_LT(p.direction_enu[2], 0);
  EXPECT_GE(p.azimuth_deg, 0);
  EXPECT_LT(p.azimuth_deg, 360);
}

TEST(SolarPosition, RefractionLiftsTheSunAtTheHorizon) {
  // Search one evening in Aalborg for the instant the geometric sun crosses 0.
  const Site site{57.0488, 9.9216, 10};
  SolarOptions geometric;
  geometric.refraction = false;
  TimePoint lo = at("2021-03-20T16:00:00Z"), hi = at("2021-03-20T19:00:00Z");
  ASSERT_GT(solar_position(site, lo, geometric).elevation_deg, 0);
  ASSERT_LT(solar_position(site, hi, geometric).elevation_deg, 0);
  for (int i = 0; i < 40; ++i) {
    const TimePoint mid = lo + (hi - lo) / 2;
    (solar_position(site, mid, geometric).elevation_deg > 0 ? lo : hi) = mid;
  }
  const SolarPosition apparent = solar_position(site, lo);
  EXPECT_NEAR(apparent.elevation_geometric_deg, 0.0, 1e-6);
  // Standard horizon refraction is about 34' at 1010 hPa, 10 deg C.
  EXPECT_NEAR(apparent.elevation_deg, 0.48, 0.1);
  EXPECT_TRUE(apparent.above_horizon);
  // Sunset is near due west at the equinox.
  EXPECT_NEAR(apparent.azimuth_deg, 270, 3);
}

TEST(SolarPosition, PolarDayAndPolarNight) {
  const Site longyearbyen{78.22, 15.65, 10};
  const Site south_pole{-90, 0, 2835};
  const Site north_pole{90, 0, 0};
  for (int h = 0; h < 24; ++h) {
    char june[32], december[32];
    std::snprintf(june, sizeof june, "2021-06-21T%02d:00:00Z", h);
    std::snprintf(december, sizeof december, "2021-12-21T%02d:00:00Z", h);
    EXPECT_TRUE(solar_position(longyearbyen, at(june)).above_horizon) << june;
    EXPECT_FALSE(solar_position(longyearbyen, at(december)).above_horizon) << december;
    EXPECT_FALSE(solar_position(south_pole, at(june)).above_horizon) << june;
    // At the pole the elevation is the declination, near 23.44 deg at the June solstice.
    const SolarPosition np = solar_position(north_pole, at(june));
    EXPECT_NEAR(np.elevation_geometric_deg, 23.43, 0.05) << june;
    EXPECT_TRUE(std::isfinite(np.azimuth_deg));
  }
}

TEST(SolarPosition, DateLineSidesAgree) {
  const TimePoint t = at("2019-01-15T03:00:00Z");
  const SolarPosition east = solar_position({-17.7, 179.99999, 0}, t);
  const SolarPosition west = solar_position({-17.7, -179.99999, 0}, t);
  const SolarPosition wrapped = solar_position({-17.7, 180.00001, 0}, t);
  EXPECT_LT(angle_deg(east.direction_enu, west.direction_enu), 1e-3);
  EXPECT_LT(angle_deg(west.direction_enu, wrapped.direction_enu), 1e-9);
}

TEST(SolarPosition, LeapSecondCountsAsElapsedTime) {
  // 2016-12-31 ended with 23:59:60: from 23:59:59 to 00:00:00 two SI seconds
  // pass, so the sun moves twice as far as in an ordinary second.
  const Site site{0, 0, 0};
  SolarOptions o;
  o.refraction = false;
  auto hour_angle_step = [&](const char* a, const char* b) {
    return angle_deg(solar_position(site, at(a), o).direction_enu,
                     solar_position(site, at(b), o).direction_enu);
  };
  const double ordinary = hour_angle_step("2016-12-31T23:59:58Z", "2016-12-31T23:59:59Z");
  const double across = hour_angle_step("2016-12-31T23:59:59Z", "2017-01-01T00:00:00Z");
  EXPECT_GT(ordinary, 0.003);
  EXPECT_NEAR(across / ordinary, 2.0, 0.01);
}

TEST(SolarPosition, ValidFrom1900To2100) {
  for (const char* t : {"1900-01-01T12:00:00Z", "1955-06-01T12:00:00Z", "2100-12-31T12:00:00Z"}) {
    const SolarPosition p = solar_position({10, 20, 0}, at(t));
    EXPECT_TRUE(std::isfinite(p.azimuth_deg) && std::isfinite(p.elevation_deg)) << t;
  }
  // Near noon at the equator in 1900 the sun must be high in the sky.
  EXPECT_GT(solar_position({0, 0, 0}, at("1900-03-21T12:00:00Z")).elevation_deg, 80);
}

TEST(SolarPosition, RejectsBadSitesAndOptions) {
  const TimePoint t = at("2021-01-01T00:00:00Z");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(solar_position({nan, 0, 0}, t), std::invalid_argument);
  EXPECT_THROW(solar_position({91, 0, 0}, t), std::invalid_argument);
  EXPECT_THROW(solar_position({0, std::numeric_limits<double>::infinity(), 0}, t), std::invalid_argument);
  EXPECT_THROW(solar_position({0, 0, nan}, t), std::invalid_argument);
  SolarOptions o;
  o.pressure_hpa = nan;
  EXPECT_THROW(solar_position({0, 0, 0}, t, o), std::invalid_argument);
  o = {};
  o.delta_t_s = nan;
  EXPECT_THROW(solar_position({0, 0, 0}, t, o), std::invalid_argument);
}

TEST(Refraction, FollowsSpaFormulaAndIsZeroBelowTheHorizon) {
  EXPECT_NEAR(refraction_deg(0.0, 1010, 10), 1.02 / (60 * std::tan((10.3 / 5.11) * M_PI / 180)), 1e-12);
  EXPECT_NEAR(refraction_deg(45.0, 1010, 10), 0.0166, 0.0005);  // ~1' at 45 deg
  EXPECT_NEAR(refraction_deg(45.0, 505, 10), refraction_deg(45.0, 1010, 10) / 2, 1e-12);
  EXPECT_EQ(refraction_deg(-1.0, 1010, 10), 0.0);
  EXPECT_EQ(refraction_deg(std::nan(""), 1010, 10), 0.0);
  EXPECT_GT(refraction_deg(10.0, 1010, 10), refraction_deg(20.0, 1010, 10));
}

TEST(EnuFromAzimuthElevation, AxesAreEastNorthUp) {
  EXPECT_LT(cv::norm(enu_from_azimuth_elevation(0, 0) - cv::Vec3d(0, 1, 0)), 1e-12);
  EXPECT_LT(cv::norm(enu_from_azimuth_elevation(90, 0) - cv::Vec3d(1, 0, 0)), 1e-12);
  EXPECT_LT(cv::norm(enu_from_azimuth_elevation(123, 90) - cv::Vec3d(0, 0, 1)), 1e-12);
}

}  // namespace
}  // namespace probeless
