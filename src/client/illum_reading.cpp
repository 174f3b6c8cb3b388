#include "probeless/client.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <stdexcept>

namespace probeless::publish {
namespace {

using nlohmann::json;

// null on the wire (a value the daemon could not compute) reads as NaN.
double number_or_nan(const json& v) { return v.is_number() ? v.get<double>() : std::nan(""); }

// `v` as N numbers; `key` names it in the error.
template <std::size_t N>
std::array<double, N> numbers_of(const json& v, const std::string& key) {
  if (!v.is_array() || v.size() != N)
    throw std::invalid_argument("ILLUM " + key + ": expected " + std::to_string(N) + " numbers");
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = number_or_nan(v[i]);
  return out;
}

template <std::size_t N>
std::array<double, N> numbers(const json& j, const char* key) {
  return numbers_of<N>(j.at(key), key);
}

IllumReading read_fields(const json& j) {
  IllumReading r;
  r.valid = j.at("valid").get<bool>();
  r.reason = j.value("reason", "");
  r.model = j.at("model").get<std::string>();
  if (const json& p = j.at("sun_present"); !p.is_null()) r.sun_present = p.get<bool>();
  // Both null in the answer to a poll before the first frame.
  if (const json& i = j.at("frame_index"); !i.is_null()) r.frame_index = i.get<std::int64_t>();
  if (const json& t = j.at("time"); t.is_string()) r.time = t.get<std::string>();
  r.frame = j.at("frame").get<std::string>();
  r.sun_direction = numbers<3>(j, "primaryLightDirection");
  r.sun_irradiance = numbers<3>(j, "primaryLightIntensity");
  r.sky_irradiance = numbers<3>(j, "sky_irradiance");
  r.ratio_sun_over_sky = numbers<3>(j, "ratio_sun_over_sky");
  r.sh_ambient = numbers<27>(j, "sphericalHarmonicsCoefficients");
  r.sh_total = numbers_of<27>(j.at("sh_total").at("coefficients"), "sh_total.coefficients");
  r.confidence = number_or_nan(j.at("confidence"));
  r.shadow_intensity = number_or_nan(j.at("shadow_intensity"));
  return r;
}

}  // namespace

std::optional<IllumReading> parse_illum(const std::string& line) {
  const json j = json::parse(line, nullptr, false);
  if (j.is_discarded()) {
    if (line.find("\"ILLUM\"") != std::string::npos)
      throw std::invalid_argument("ILLUM line is not valid JSON");
    return std::nullopt;
  }
  if (!j.is_object() || j.value("class", "") != "ILLUM") return std::nullopt;
  try {
    IllumReading r = read_fields(j);
    r.json = line;
    return r;
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("ILLUM: ") + e.what());
  }
}

}  // namespace probeless::publish
