// probeless sun --lat L --lon L --time ISO8601 [...] [--json]: the sun's
// topocentric azimuth/elevation for a site and instant (src/sun, docs/sun.md).
#include "cli/commands.hpp"
#include "probeless/site.hpp"
#include "probeless/sun.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <optional>
#include <stdexcept>

namespace probeless::cli {
namespace {

struct SunArgs {
  std::string lat, lon, time;
  double height_m = 0;
  bool no_refraction = false;
  double pressure_hpa = 1010.0, temperature_c = 10.0;
  std::optional<double> delta_t_s;
  bool json = false;
};

int run(const SunArgs& args) {
  const LatLon ll = parse_latitude_longitude(args.lat, args.lon);
  const auto t = parse_iso8601_utc(args.time);
  if (!t)
    throw std::invalid_argument("--time \"" + args.time +
                                "\" is not ISO 8601 UTC (YYYY-MM-DDThh:mm:ss[.f]Z)");
  SolarOptions options;
  options.refraction = !args.no_refraction;
  options.pressure_hpa = args.pressure_hpa;
  options.temperature_c = args.temperature_c;
  options.delta_t_s = args.delta_t_s;
  const Site site{ll.latitude_deg, ll.longitude_deg, args.height_m};
  const SolarPosition p = solar_position(site, *t, options);
  if (args.json) {
    const nlohmann::json j = {
        {"azimuth_deg", p.azimuth_deg},
        {"elevation_deg", p.elevation_deg},
        {"zenith_deg", p.zenith_deg},
        {"direction_enu", {p.direction_enu[0], p.direction_enu[1], p.direction_enu[2]}}};
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::printf("site       %.6f, %.6f, %.1f m\n", site.latitude_deg, site.longitude_deg, site.height_m);
  std::printf("time       %s\n", format_iso8601_utc(*t).c_str());
  std::printf("azimuth    %.4f deg (from north, clockwise)\n", p.azimuth_deg);
  std::printf("elevation  %.4f deg (%s; geometric %.4f deg)%s\n", p.elevation_deg,
              options.refraction ? "refracted" : "no refraction", p.elevation_geometric_deg,
              p.above_horizon ? "" : "  -- below the horizon");
  std::printf("zenith     %.4f deg\n", p.zenith_deg);
  std::printf("direction  E %.6f  N %.6f  U %.6f\n", p.direction_enu[0], p.direction_enu[1],
              p.direction_enu[2]);
  return 0;
}

const Registration reg{
    "sun", [](CLI::App& app) {
      auto args = std::make_shared<SunArgs>();
      auto* cmd = app.add_subcommand("sun", "solar azimuth/elevation for a site and a UTC time");
      cmd->add_option(
             "--lat", args->lat,
             "latitude (decimal or DMS), or a whole position: \"lat, lon\", UTM \"32V 552340 6322175\", "
             "MGRS")
          ->required();
      cmd->add_option("--lon", args->lon,
                      "longitude (decimal or DMS); omit when --lat holds the whole position");
      cmd->add_option("--height", args->height_m, "height above the WGS84 ellipsoid, metres (default 0)");
      cmd->add_option("--time", args->time, "UTC instant, ISO 8601 with Z, e.g. 2021-06-21T12:00:00Z")
          ->required();
      cmd->add_flag("--no-refraction", args->no_refraction,
                    "geometric elevation, without atmospheric refraction");
      cmd->add_option("--pressure", args->pressure_hpa, "air pressure for refraction, hPa (default 1010)");
      cmd->add_option("--temperature", args->temperature_c,
                      "air temperature for refraction, deg C (default 10)");
      cmd->add_option("--delta-t", args->delta_t_s, "TT - UT1 in seconds (default: the built-in model)");
      cmd->add_flag("--json", args->json, "print one JSON line");
      cmd->callback([args] { run_command("sun", [args] { return run(*args); }); });
    }};

}  // namespace
}  // namespace probeless::cli
