#include "probeless/config_table.hpp"

#include <cmath>

namespace probeless {

ConfigTable::ConfigTable(const toml::table* table, std::string section, std::string file)
    : table_(table), section_(std::move(section)), file_(std::move(file)) {}

const toml::node* ConfigTable::find(const std::string& key) {
  read_.insert(key);
  return table_ ? table_->get(key) : nullptr;
}

int ConfigTable::line_of(const toml::node* node) const {
  if (node) return static_cast<int>(node->source().begin.line);
  return table_ ? static_cast<int>(table_->source().begin.line) : 0;
}

void ConfigTable::fail(const std::string& key, const std::string& what) const {
  const toml::node* node = table_ ? table_->get(key) : nullptr;
  throw InputError(file_, line_of(node), "[" + section_ + "] " + key + ": " + what);
}

void ConfigTable::read(const std::string& key, std::string& out) {
  const toml::node* n = find(key);
  if (!n) return;
  if (!n->is_string()) fail(key, "expected a string");
  out = n->as_string()->get();
}

void ConfigTable::read(const std::string& key, bool& out) {
  const toml::node* n = find(key);
  if (!n) return;
  if (!n->is_boolean()) fail(key, "expected true or false");
  out = n->as_boolean()->get();
}

void ConfigTable::read(const std::string& key, double& out, double min, double max) {
  const auto v = read_optional(key, min, max);
  if (v) out = *v;
}

std::optional<double> ConfigTable::read_optional(const std::string& key, double min, double max) {
  const toml::node* n = find(key);
  if (!n) return std::nullopt;
  if (!n->is_number()) fail(key, "expected a number");
  const double v =
      n->is_integer() ? static_cast<double>(n->as_integer()->get()) : n->as_floating_point()->get();
  if (!std::isfinite(v) || v < min || v > max)
    fail(key, "must be from " + std::to_string(min) + " to " + std::to_string(max));
  return v;
}

void ConfigTable::read(const std::string& key, std::int64_t& out, std::int64_t min, std::int64_t max) {
  const toml::node* n = find(key);
  if (!n) return;
  if (!n->is_integer()) fail(key, "expected an integer");
  const std::int64_t v = n->as_integer()->get();
  if (v < min || v > max) fail(key, "must be from " + std::to_string(min) + " to " + std::to_string(max));
  out = v;
}

std::optional<std::variant<double, std::string>> ConfigTable::read_number_or_string(const std::string& key) {
  const toml::node* n = find(key);
  if (!n) return std::nullopt;
  if (n->is_string()) return n->as_string()->get();
  if (n->is_number()) {
    const double v =
        n->is_integer() ? static_cast<double>(n->as_integer()->get()) : n->as_floating_point()->get();
    if (!std::isfinite(v)) fail(key, "must be finite");
    return v;
  }
  fail(key, "expected a number (degrees) or a string");
}

void ConfigTable::read(const std::string& key, std::vector<std::string>& out) {
  const toml::node* n = find(key);
  if (!n) return;
  if (n->is_string()) {
    out = {n->as_string()->get()};
    return;
  }
  if (!n->is_array()) fail(key, "expected a string or an array of strings");
  std::vector<std::string> values;
  for (const toml::node& item : *n->as_array()) {
    if (!item.is_string()) fail(key, "expected an array of strings");
    values.push_back(item.as_string()->get());
  }
  out = std::move(values);
}

const toml::table* ConfigTable::read_table(const std::string& key) {
  const toml::node* n = find(key);
  if (!n) return nullptr;
  if (!n->is_table()) fail(key, "expected a [" + section_ + "." + key + "] table");
  return n->as_table();
}

void ConfigTable::unknown_keys_are_errors() const {
  if (!table_) return;
  for (const auto& [key, node] : *table_) {
    const std::string k(key.str());
    if (!read_.count(k))
      throw InputError(file_, static_cast<int>(node.source().begin.line),
                       "[" + section_ + "] " + k + ": unknown key");
  }
}

}  // namespace probeless
