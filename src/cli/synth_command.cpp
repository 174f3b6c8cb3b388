// probeless synth DIR: renders a synthetic stereo recording with ground truth
// (see docs/synth.md).
#include "cli/commands.hpp"
#include "cli/progress.hpp"
#include "probeless/error.hpp"
#include "probeless/synth.hpp"

#include <chrono>
#include <iostream>
#include <memory>

namespace {

struct SynthOptions {
  std::string dir;
  std::string time;
  std::string sun_irradiance;
  std::string sky_radiance;
  std::vector<std::string> exposure_steps;
  std::vector<std::string> clouds;
  std::optional<double> sun_azimuth, sun_elevation;
  bool no_sun = false;
  probeless::SynthConfig config;
};

int run_synth(SynthOptions& o) {
  using namespace probeless;
  SynthConfig& c = o.config;
  if (!o.time.empty()) {
    const auto t = parse_iso8601_utc(o.time);
    if (!t)
      throw InputError("--time", 0, "expected ISO 8601 UTC like 2024-04-18T08:00:00Z, got '" + o.time + "'");
    c.t_first = *t;
  }
  if (!o.sun_irradiance.empty()) c.sun_irradiance_rgb = parse_rgb(o.sun_irradiance, "--sun-irradiance");
  if (!o.sky_radiance.empty()) c.sky_radiance_rgb = parse_rgb(o.sky_radiance, "--sky-radiance");
  for (const auto& s : o.exposure_steps) c.exposure_steps.push_back(parse_frame_factor(s, "--exposure-step"));
  for (const auto& s : o.clouds) c.clouds.push_back(parse_frame_factor(s, "--cloud"));
  c.sun_azimuth_deg = o.sun_azimuth;
  c.sun_elevation_deg = o.sun_elevation;
  c.sun = !o.no_sun;
  auto bar = std::make_shared<cli::ProgressBar>("synth", static_cast<std::size_t>(c.frames));
  c.progress = [bar](int done, int) { bar->update(static_cast<std::size_t>(done)); };
  const auto start = std::chrono::steady_clock::now();
  write_synthetic_recording(o.dir, c);
  bar->finish();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "wrote " << c.frames << " frames (" << c.width << "x" << c.height << ") with truth to "
            << o.dir << " in " << s << " s\n";
  return 0;
}

const probeless::cli::Registration reg{
    "synth", [](CLI::App& app) {
      auto o = std::make_shared<SynthOptions>();
      auto* cmd = app.add_subcommand(
          "synth", "render a synthetic stereo recording (recording-v1) with truth (truth-v1)");
      probeless::SynthConfig& c = o->config;
      cmd->add_option("dir", o->dir, "output directory")->required();
      cmd->add_option("--seed", c.seed, "texture, sampling and noise seed")->capture_default_str();
      cmd->add_option("--width", c.width, "image width, px")->capture_default_str();
      cmd->add_option("--height", c.height, "image height, px")->capture_default_str();
      cmd->add_option("--frames", c.frames, "number of frames")->capture_default_str();
      cmd->add_option("--interval", c.interval_s, "seconds between frames")->capture_default_str();
      cmd->add_option("--lat", c.site.latitude_deg, "site latitude, deg north")->capture_default_str();
      cmd->add_option("--lon", c.site.longitude_deg, "site longitude, deg east")->capture_default_str();
      cmd->add_option("--height-m", c.site.height_m, "site height above the ellipsoid, m")
          ->capture_default_str();
      cmd->add_option("--time", o->time, "first frame, ISO 8601 UTC (default 2024-04-18T08:00:00Z)");
      cmd->add_option("--sun-azimuth", o->sun_azimuth,
                      "sun azimuth, deg from north clockwise (overrides the ephemeris)");
      cmd->add_option("--sun-elevation", o->sun_elevation,
                      "apparent sun elevation, deg (with --sun-azimuth)");
      cmd->add_option("--sun-irradiance", o->sun_irradiance, "E_sun_perp as R,G,B (default 620,582.8,527)");
      cmd->add_option("--sky-radiance", o->sky_radiance, "L_sky as R,G,B (default 69.7,74.2,80.5)");
      cmd->add_option("--sky-horizon", c.sky_horizon,
                      "sky brightening towards the horizon: L x (1 + A (1 - d_z))")
          ->capture_default_str();
      cmd->add_option("--sky-circumsolar", c.sky_circumsolar,
                      "sky brightening around the sun: L x (1 + B max(0, d.s)^power)")
          ->capture_default_str();
      cmd->add_option("--sky-circumsolar-power", c.sky_circumsolar_power,
                      "power of the circumsolar brightening (larger: narrower)")
          ->capture_default_str();
      cmd->add_flag("--no-sun", o->no_sun, "overcast: no direct sun");
      cmd->add_option("--noise", c.noise_sigma_dn, "Gaussian noise sigma, 8-bit DN")->capture_default_str();
      cmd->add_option("--exposure-step", o->exposure_steps,
                      "FRAME:FACTOR exposure factor from FRAME on (repeatable)");
      cmd->add_option("--cloud", o->clouds, "FRAME:FACTOR sun strength factor from FRAME on (repeatable)");
      cmd->add_option("--exposure-k", c.exposure_K, "K of linear = K*factor*L (0 = automatic)")
          ->capture_default_str();
      cmd->add_flag("--wet-patch", c.wet_patch,
                    "a grey darkening of the ground appears halfway (not a shadow)");
      cmd->add_flag("--pan-tilt", c.pan_tilt, "pan 6 deg and tilt -3 deg during the middle third");
      cmd->add_flag("--with-disparity", c.with_disparity,
                    "write camera-supplied disparity from the true depth");
      cmd->add_flag("--white", c.white_surfaces, "all surfaces white, untextured (model checks)");
      cmd->add_flag("!--no-interreflection", c.interreflection,
                    "no bounce of light between surfaces (the paper's model exactly)");
      cmd->add_flag("!--no-wall", c.with_wall, "leave out the wall");
      cmd->add_flag("!--no-box", c.with_box, "leave out the box");
      cmd->add_flag("!--no-occluder", c.with_occluder, "leave out the walker");
      cmd->add_option("--sky-samples", c.sky_samples, "sky visibility samples per pixel (static scene)")
          ->capture_default_str();
      cmd->callback([o] { probeless::cli::run_command("synth", [o] { return run_synth(*o); }); });
    }};

}  // namespace
