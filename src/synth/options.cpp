// Parsing of the synth options' small value syntaxes and config validation.
#include "probeless/error.hpp"
#include "probeless/synth.hpp"

#include <charconv>
#include <cmath>
#include <string>

namespace probeless {

namespace {

double parse_number(std::string_view text, const std::string& option, const std::string& whole) {
  const std::string s(text);
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (s.empty() || used != s.size() || !std::isfinite(v))
    throw InputError(option, 0,
                     "expected a finite number, got '" + std::string(text) + "' in '" + whole + "'");
  return v;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw InputError("synth", 0, what);
}

bool finite_non_negative(const cv::Vec3d& v) {
  for (int c = 0; c < 3; ++c)
    if (!std::isfinite(v[c]) || v[c] < 0) return false;
  return true;
}

}  // namespace

FrameFactor parse_frame_factor(std::string_view text, const std::string& option) {
  const std::string whole(text);
  const auto colon = text.find(':');
  if (colon == std::string_view::npos)
    throw InputError(option, 0, "expected FRAME:FACTOR, got '" + whole + "'");
  const std::string_view frame_text = text.substr(0, colon);
  int frame = 0;
  const auto [ptr, ec] = std::from_chars(frame_text.data(), frame_text.data() + frame_text.size(), frame);
  if (ec != std::errc() || ptr != frame_text.data() + frame_text.size() || frame < 0)
    throw InputError(option, 0, "expected a frame index >= 0 before ':', got '" + whole + "'");
  const double factor = parse_number(text.substr(colon + 1), option, whole);
  if (factor < 0) throw InputError(option, 0, "the factor must be >= 0, got '" + whole + "'");
  return {frame, factor};
}

cv::Vec3d parse_rgb(std::string_view text, const std::string& option) {
  const std::string whole(text);
  cv::Vec3d v;
  for (int c = 0; c < 3; ++c) {
    const auto comma = text.find(',');
    if ((c < 2) != (comma != std::string_view::npos))
      throw InputError(option, 0, "expected R,G,B (three numbers), got '" + whole + "'");
    v[c] = parse_number(text.substr(0, comma), option, whole);
    if (v[c] < 0) throw InputError(option, 0, "values must be >= 0, got '" + whole + "'");
    text = comma == std::string_view::npos ? std::string_view{} : text.substr(comma + 1);
  }
  return v;
}

void validate_synth_config(const SynthConfig& c) {
  require(c.width >= 8 && c.width <= 8192, "width must be in 8..8192, got " + std::to_string(c.width));
  require(c.height >= 8 && c.height <= 8192, "height must be in 8..8192, got " + std::to_string(c.height));
  require(c.frames >= 1 && c.frames <= 100000,
          "frames must be in 1..100000, got " + std::to_string(c.frames));
  require(std::isfinite(c.interval_s) && c.interval_s >= 1e-3 && c.interval_s <= 3600,
          "interval_s must be in 0.001..3600 s");
  require(std::isfinite(c.site.latitude_deg) && std::abs(c.site.latitude_deg) <= 90,
          "latitude must be in -90..90");
  require(std::isfinite(c.site.longitude_deg) && std::abs(c.site.longitude_deg) <= 360,
          "longitude must be in -360..360");
  require(std::isfinite(c.site.height_m), "site height must be finite");
  if (c.sun_azimuth_deg) require(std::isfinite(*c.sun_azimuth_deg), "sun azimuth must be finite");
  if (c.sun_elevation_deg)
    require(std::isfinite(*c.sun_elevation_deg) && std::abs(*c.sun_elevation_deg) <= 90,
            "sun elevation must be in -90..90");
  require(finite_non_negative(c.sun_irradiance_rgb), "sun irradiance must be finite and >= 0");
  require(finite_non_negative(c.sky_radiance_rgb), "sky radiance must be finite and >= 0");
  require(std::isfinite(c.sky_horizon) && c.sky_horizon >= 0 && c.sky_horizon <= 100,
          "sky horizon brightening must be in 0..100");
  require(std::isfinite(c.sky_circumsolar) && c.sky_circumsolar >= 0 && c.sky_circumsolar <= 100,
          "sky circumsolar brightening must be in 0..100");
  require(std::isfinite(c.sky_circumsolar_power) && c.sky_circumsolar_power >= 1 &&
              c.sky_circumsolar_power <= 1000,
          "sky circumsolar power must be in 1..1000");
  require(c.sky_radiance_rgb[0] + c.sky_radiance_rgb[1] + c.sky_radiance_rgb[2] > 0,
          "sky radiance must not be 0");
  require(std::isfinite(c.fx) && c.fx >= 0, "fx must be >= 0 (0 = 66 deg field of view)");
  require(std::isfinite(c.baseline_m) && c.baseline_m > 0 && c.baseline_m < 10,
          "baseline must be in (0, 10) m");
  require(std::isfinite(c.camera_height_m) && c.camera_height_m > 0.1 && c.camera_height_m < 100,
          "camera height must be in (0.1, 100) m");
  require(std::isfinite(c.pitch_down_deg) && c.pitch_down_deg > 0 && c.pitch_down_deg < 89,
          "pitch down must be in (0, 89) deg");
  require(std::isfinite(c.view_azimuth_deg), "view azimuth must be finite");
  require(std::isfinite(c.exposure_K) && c.exposure_K >= 0, "exposure K must be >= 0 (0 = automatic)");
  require(std::isfinite(c.noise_sigma_dn) && c.noise_sigma_dn >= 0 && c.noise_sigma_dn <= 100,
          "noise sigma must be in 0..100 DN");
  for (const auto* steps : {&c.exposure_steps, &c.clouds})
    for (const FrameFactor& s : *steps) {
      require(s.frame >= 0 && s.frame < c.frames,
              "step frame " + std::to_string(s.frame) + " is outside 0.." + std::to_string(c.frames - 1));
      require(std::isfinite(s.factor) && s.factor >= 0 && s.factor <= 1000,
              "step factors must be in 0..1000");
    }
  for (const FrameFactor& s : c.exposure_steps) require(s.factor > 0, "exposure factors must be > 0");
  require(c.sky_samples >= 1 && c.sky_samples <= 65536, "sky_samples must be in 1..65536");
  // More than sky_samples uses them all (the bounce reuses the sky pattern).
  require(c.indirect_samples >= 1 && c.indirect_samples <= 65536, "indirect_samples must be in 1..65536");
  require(c.occluder_sky_samples >= 1 && c.occluder_sky_samples <= 65536,
          "occluder_sky_samples must be in 1..65536");
}

}  // namespace probeless
