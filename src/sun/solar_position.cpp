// Topocentric solar position on ERFA.
//
// Path (see docs/sun.md): UTC -> TAI -> TT (eraUtctai, eraTaitt: leap seconds),
// UT1 = TT - Delta T. eraApco builds the astrometry context for the site from
// the Earth's heliocentric/barycentric position and velocity (eraEpv00), the
// IAU 2006/2000A bias-precession-nutation (eraPnm06a, eraS06) and the Earth
// rotation angle (eraEra00). The context holds the observer's own heliocentric
// position (eh, em: Earth centre + site, so topocentric parallax is included)
// and barycentric velocity (v: orbital + diurnal). The sun as seen from the
// site is then -eh at distance em; eraAb applies aberration (annual + diurnal),
// bpn rotates GCRS to CIRS, and eraAtioq gives observed azimuth and zenith
// distance. ERFA's refraction is switched off (refa = refb = 0) and SPA's
// formula is applied instead (refraction_deg), since ERFA's two-term model is
// not meant for the last few degrees above the horizon.
#include "probeless/sun.hpp"

#include <erfa.h>
#include <erfam.h>

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

namespace probeless {
namespace {

constexpr double kDegPerRad = 180.0 / ERFA_DPI;

struct JulianDates {
  double tt1, tt2;    // TT as a two-part Julian date
  double ut11, ut12;  // UT1
};

// ERFA knows UTC from 1960 on; before that the input is taken as UT1.
constexpr int kFirstUtcYear = 1960;

JulianDates julian_dates(TimePoint t, const std::optional<double>& delta_t_override) {
  using namespace std::chrono;
  const auto day = floor<days>(t);
  const year_month_day ymd{day};
  const hh_mm_ss<nanoseconds> hms{t - day};
  const int year = static_cast<int>(ymd.year());
  const int month = static_cast<int>(static_cast<unsigned>(ymd.month()));
  const int dom = static_cast<int>(static_cast<unsigned>(ymd.day()));
  const double seconds = static_cast<double>(hms.seconds().count()) + hms.subseconds().count() * 1e-9;
  const double delta_t = delta_t_override ? *delta_t_override : delta_t_model_s(decimal_year(t));

  JulianDates jd{};
  if (year >= kFirstUtcYear) {
    double utc1 = 0, utc2 = 0, tai1 = 0, tai2 = 0;
    if (eraDtf2d("UTC", year, month, dom, static_cast<int>(hms.hours().count()),
                 static_cast<int>(hms.minutes().count()), seconds, &utc1, &utc2) < 0 ||
        eraUtctai(utc1, utc2, &tai1, &tai2) < 0 || eraTaitt(tai1, tai2, &jd.tt1, &jd.tt2) != 0) {
      throw std::invalid_argument("solar_position: time " + format_iso8601_utc(t) +
                                  " is outside ERFA's calendar");
    }
    jd.ut11 = jd.tt1;
    jd.ut12 = jd.tt2 - delta_t / ERFA_DAYSEC;
  } else {
    if (eraDtf2d("UT1", year, month, dom, static_cast<int>(hms.hours().count()),
                 static_cast<int>(hms.minutes().count()), seconds, &jd.ut11, &jd.ut12) < 0) {
      throw std::invalid_argument("solar_position: time " + format_iso8601_utc(t) +
                                  " is outside ERFA's calendar");
    }
    jd.tt1 = jd.ut11;
    jd.tt2 = jd.ut12 + delta_t / ERFA_DAYSEC;
  }
  return jd;
}

void validate(const Site& site, const SolarOptions& o) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("solar_position: " + what); };
  if (!std::isfinite(site.latitude_deg) || std::abs(site.latitude_deg) > 90.0)
    fail("latitude " + std::to_string(site.latitude_deg) + " deg is not in [-90, 90]");
  if (!std::isfinite(site.longitude_deg) || std::abs(site.longitude_deg) > 540.0)
    fail("longitude " + std::to_string(site.longitude_deg) + " deg is not in [-540, 540]");
  if (!std::isfinite(site.height_m) || std::abs(site.height_m) > 100e3)
    fail("height " + std::to_string(site.height_m) + " m is not within 100 km of the ellipsoid");
  if (o.refraction && (!std::isfinite(o.pressure_hpa) || o.pressure_hpa < 0))
    fail("pressure " + std::to_string(o.pressure_hpa) + " hPa is not a non-negative number");
  if (o.refraction && (!std::isfinite(o.temperature_c) || o.temperature_c <= -100 || o.temperature_c >= 100))
    fail("temperature " + std::to_string(o.temperature_c) + " deg C is not in (-100, 100)");
  if (o.delta_t_s && (!std::isfinite(*o.delta_t_s) || std::abs(*o.delta_t_s) > 1e6))
    fail("delta T " + std::to_string(*o.delta_t_s) + " s is not a finite number of plausible size");
}

}  // namespace

cv::Vec3d enu_from_azimuth_elevation(double azimuth_deg, double elevation_deg) {
  const double az = azimuth_deg / kDegPerRad, el = elevation_deg / kDegPerRad;
  return {std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el)};
}

double refraction_deg(double e, double pressure_hpa, double temperature_c) {
  constexpr double kBelowApparentHorizon = -(0.26667 + 0.5667);
  if (!std::isfinite(e) || !std::isfinite(pressure_hpa) || !std::isfinite(temperature_c)) return 0.0;
  if (e < kBelowApparentHorizon) return 0.0;
  return (pressure_hpa / 1010.0) * (283.0 / (273.0 + temperature_c)) * 1.02 /
         (60.0 * std::tan((e + 10.3 / (e + 5.11)) / kDegPerRad));
}

SolarPosition solar_position(const Site& site, TimePoint t, const SolarOptions& options) {
  validate(site, options);
  const JulianDates jd = julian_dates(t, options.delta_t_s);

  double earth_helio[2][3], earth_bary[2][3];
  eraEpv00(jd.tt1, jd.tt2, earth_helio, earth_bary);  // status 1 = outside 1900-2100: still usable
  double npb[3][3];
  eraPnm06a(jd.tt1, jd.tt2, npb);
  double x = 0, y = 0;
  eraBpn2xy(npb, &x, &y);
  const double s = eraS06(jd.tt1, jd.tt2, x, y);
  const double era = eraEra00(jd.ut11, jd.ut12);
  const double sp = eraSp00(jd.tt1, jd.tt2);

  eraASTROM astrom;
  eraApco(jd.tt1, jd.tt2, earth_bary, earth_helio[0], x, y, s, era, site.longitude_deg / kDegPerRad,
          site.latitude_deg / kDegPerRad, site.height_m, 0.0, 0.0, sp, 0.0, 0.0, &astrom);

  // Sun from the site: the negated heliocentric direction of the observer.
  double natural[3] = {-astrom.eh[0], -astrom.eh[1], -astrom.eh[2]};
  double proper[3], cirs[3];
  eraAb(natural, astrom.v, astrom.em, astrom.bm1, proper);
  eraRxp(astrom.bpn, proper, cirs);
  double ri = 0, di = 0;
  eraC2s(cirs, &ri, &di);
  double azimuth = 0, zenith = 0, hour_angle = 0, dec = 0, ra = 0;
  eraAtioq(ri, di, &astrom, &azimuth, &zenith, &hour_angle, &dec, &ra);

  SolarPosition p;
  p.azimuth_deg = std::fmod(azimuth * kDegPerRad + 360.0, 360.0);
  if (p.azimuth_deg >= 360.0) p.azimuth_deg = 0.0;
  p.elevation_geometric_deg = 90.0 - zenith * kDegPerRad;
  p.elevation_deg = p.elevation_geometric_deg;
  if (options.refraction)
    p.elevation_deg += refraction_deg(p.elevation_geometric_deg, options.pressure_hpa, options.temperature_c);
  p.zenith_deg = 90.0 - p.elevation_deg;
  p.direction_enu = enu_from_azimuth_elevation(p.azimuth_deg, p.elevation_deg);
  p.above_horizon = p.elevation_deg > 0.0;
  return p;
}

}  // namespace probeless
