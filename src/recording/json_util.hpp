// Internal: small helpers that turn nlohmann::json look-ups into InputErrors
// naming the file, the line and the key path.
#pragma once

#include "probeless/error.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace probeless {

struct JsonContext {
  std::string file;
  int line = 0;
  std::string prefix;  // key path so far, e.g. "camera."

  [[noreturn]] void fail(const std::string& what) const { throw InputError(file, line, prefix + what); }
  JsonContext within(const std::string& key) const { return {file, line, prefix + key + "."}; }
};

// Parses JSON text; a syntax error becomes an InputError with the line of the
// error inside the text (offset by base_line for one-object-per-line files).
nlohmann::json parse_json_text(const std::string& text, const std::string& file, int base_line);

double require_number(const nlohmann::json& obj, const std::string& key, const JsonContext& ctx);
double require_positive(const nlohmann::json& obj, const std::string& key, const JsonContext& ctx);
int require_int(const nlohmann::json& obj, const std::string& key, const JsonContext& ctx);
std::string require_string(const nlohmann::json& obj, const std::string& key, const JsonContext& ctx);
// Optional keys: `fallback` when absent; a value of another type is an error.
std::string optional_string(const nlohmann::json& obj, const std::string& key, const std::string& fallback,
                            const JsonContext& ctx);
bool optional_bool(const nlohmann::json& obj, const std::string& key, bool fallback, const JsonContext& ctx);
const nlohmann::json& require_object(const nlohmann::json& obj, const std::string& key,
                                     const JsonContext& ctx);
std::vector<double> require_numbers(const nlohmann::json& obj, const std::string& key, std::size_t count,
                                    const JsonContext& ctx);

}  // namespace probeless
