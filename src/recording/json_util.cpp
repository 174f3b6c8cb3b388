#include "recording/json_util.hpp"

#include <cmath>

namespace probeless {

using nlohmann::json;

double require_number(const json& obj, const std::string& key, const JsonContext& ctx) {
  if (!obj.contains(key)) ctx.fail(key + ": missing");
  const json& v = obj[key];
  if (!v.is_number()) ctx.fail(key + ": expected a number, got " + v.dump());
  const double d = v.get<double>();
  if (!std::isfinite(d)) ctx.fail(key + ": not finite");
  return d;
}

double require_positive(const json& obj, const std::string& key, const JsonContext& ctx) {
  const double d = require_number(obj, key, ctx);
  if (!(d > 0)) ctx.fail(key + ": must be positive, got " + obj[key].dump());
  return d;
}

int require_int(const json& obj, const std::string& key, const JsonContext& ctx) {
  if (!obj.contains(key)) ctx.fail(key + ": missing");
  const json& v = obj[key];
  if (!v.is_number_integer()) ctx.fail(key + ": expected an integer, got " + v.dump());
  const auto i = v.get<std::int64_t>();
  if (i < INT32_MIN || i > INT32_MAX) ctx.fail(key + ": out of range");
  return static_cast<int>(i);
}

std::string require_string(const json& obj, const std::string& key, const JsonContext& ctx) {
  if (!obj.contains(key)) ctx.fail(key + ": missing");
  const json& v = obj[key];
  if (!v.is_string()) ctx.fail(key + ": expected a string, got " + v.dump());
  return v.get<std::string>();
}

std::string optional_string(const json& obj, const std::string& key, const std::string& fallback,
                            const JsonContext& ctx) {
  if (!obj.contains(key)) return fallback;
  return require_string(obj, key, ctx);
}

bool optional_bool(const json& obj, const std::string& key, bool fallback, const JsonContext& ctx) {
  if (!obj.contains(key)) return fallback;
  const json& v = obj[key];
  if (!v.is_boolean()) ctx.fail(key + ": expected true or false, got " + v.dump());
  return v.get<bool>();
}

const json& require_object(const json& obj, const std::string& key, const JsonContext& ctx) {
  if (!obj.contains(key)) ctx.fail(key + ": missing");
  const json& v = obj[key];
  if (!v.is_object()) ctx.fail(key + ": expected an object");
  return v;
}

std::vector<double> require_numbers(const json& obj, const std::string& key, std::size_t count,
                                    const JsonContext& ctx) {
  if (!obj.contains(key)) ctx.fail(key + ": missing");
  const json& v = obj[key];
  if (!v.is_array() || v.size() != count)
    ctx.fail(key + ": expected an array of " + std::to_string(count) + " numbers");
  std::vector<double> out;
  for (const auto& e : v) {
    if (!e.is_number() || !std::isfinite(e.get<double>()))
      ctx.fail(key + ": expected an array of " + std::to_string(count) + " finite numbers");
    out.push_back(e.get<double>());
  }
  return out;
}

}  // namespace probeless
