// Delta T = TT - UT1: observed IERS values where they exist, Espenak & Meeus'
// polynomials elsewhere (see sun.hpp for the pieces and docs/sun.md for the
// uncertainty outside the observed span).
#include "probeless/sun.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <iterator>

namespace probeless {
namespace {

struct DeltaTSample {
  double year;
  double delta_t_s;
};

constexpr DeltaTSample kObserved[] = {
#include "delta_t_table.inc"
};

constexpr double kHoldUntil = 2026.0;   // the observed value is held this long
constexpr double kBlendUntil = 2050.0;  // then blended into Espenak-Meeus

// Espenak & Meeus (2006), "Polynomial expressions for Delta T",
// https://eclipse.gsfc.nasa.gov/SEhelp/deltatpoly2004.html
double espenak_meeus(double y) {
  auto u_1820 = [](double yr) { return (yr - 1820.0) / 100.0; };
  if (y < -500) {
    const double u = u_1820(y);
    return -20 + 32 * u * u;
  }
  if (y < 500) {
    const double u = y / 100.0;
    return 10583.6 +
           u * (-1014.41 +
                u * (33.78311 + u * (-5.952053 + u * (-0.1798452 + u * (0.022174192 + u * 0.0090316521)))));
  }
  if (y < 1600) {
    const double u = (y - 1000.0) / 100.0;
    return 1574.2 +
           u * (-556.01 +
                u * (71.23472 + u * (0.319781 + u * (-0.8503463 + u * (-0.005050998 + u * 0.0083572073)))));
  }
  if (y < 1700) {
    const double t = y - 1600.0;
    return 120 + t * (-0.9808 + t * (-0.01532 + t / 7129.0));
  }
  if (y < 1800) {
    const double t = y - 1700.0;
    return 8.83 + t * (0.1603 + t * (-0.0059285 + t * (0.00013336 - t / 1174000.0)));
  }
  if (y < 1860) {
    const double t = y - 1800.0;
    return 13.72 +
           t * (-0.332447 +
                t * (0.0068612 +
                     t * (0.0041116 + t * (-0.00037436 +
                                           t * (0.0000121272 + t * (-0.0000001699 + t * 0.000000000875))))));
  }
  if (y < 1900) {
    const double t = y - 1860.0;
    return 7.62 + t * (0.5737 + t * (-0.251754 + t * (0.01680668 + t * (-0.0004473624 + t / 233174.0))));
  }
  if (y < 1920) {
    const double t = y - 1900.0;
    return -2.79 + t * (1.494119 + t * (-0.0598939 + t * (0.0061966 - t * 0.000197)));
  }
  if (y < 1941) {
    const double t = y - 1920.0;
    return 21.20 + t * (0.84493 + t * (-0.076100 + t * 0.0020936));
  }
  if (y < 1961) {
    const double t = y - 1950.0;
    return 29.07 + t * (0.407 + t * (-1.0 / 233.0 + t / 2547.0));
  }
  if (y < 1986) {
    const double t = y - 1975.0;
    return 45.45 + t * (1.067 + t * (-1.0 / 260.0 - t / 718.0));
  }
  if (y < 2005) {
    const double t = y - 2000.0;
    return 63.86 + t * (0.3345 + t * (-0.060374 + t * (0.0017275 + t * (0.000651814 + t * 0.00002373599))));
  }
  if (y < 2050) {
    const double t = y - 2000.0;
    return 62.92 + t * (0.32217 + t * 0.005589);
  }
  if (y < 2150) {
    const double u = u_1820(y);
    return -20 + 32 * u * u - 0.5628 * (2150.0 - y);
  }
  const double u = u_1820(y);
  return -20 + 32 * u * u;
}

}  // namespace

double delta_t_model_s(double y) {
  if (!std::isfinite(y)) return std::nan("");
  const DeltaTSample& first = kObserved[0];
  const DeltaTSample& last = kObserved[std::size(kObserved) - 1];
  if (y < first.year || y >= kBlendUntil) return espenak_meeus(y);
  if (y <= last.year) {
    // Linear interpolation between the half-yearly observed samples.
    const auto* hi = std::begin(kObserved);
    while (hi->year < y) ++hi;
    if (hi == std::begin(kObserved)) return hi->delta_t_s;
    const auto* lo = hi - 1;
    const double f = (y - lo->year) / (hi->year - lo->year);
    return lo->delta_t_s + f * (hi->delta_t_s - lo->delta_t_s);
  }
  if (y <= kHoldUntil) return last.delta_t_s;
  const double f = (y - kHoldUntil) / (kBlendUntil - kHoldUntil);
  return last.delta_t_s + f * (espenak_meeus(kBlendUntil) - last.delta_t_s);
}

double decimal_year(TimePoint t) {
  using namespace std::chrono;
  const auto day = floor<days>(t);
  const year_month_day ymd{day};
  const sys_days start{ymd.year() / January / 1};
  const sys_days next{(ymd.year() + years{1}) / January / 1};
  const double elapsed = duration<double>(t - start).count();
  const double length = duration<double>(next - start).count();
  return static_cast<int>(ymd.year()) + elapsed / length;
}

}  // namespace probeless
