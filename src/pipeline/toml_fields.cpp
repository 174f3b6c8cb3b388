#include "pipeline/toml_fields.hpp"

#include <cmath>
#include <limits>

namespace probeless {

const toml::node* TomlFields::find(const std::string& key) {
  known_.insert(key);
  return table_.get(key);
}

int TomlFields::line_of(const std::string& key) const {
  if (const toml::node* n = table_.get(key)) return static_cast<int>(n->source().begin.line);
  return static_cast<int>(table_.source().begin.line);
}

void TomlFields::fail(const std::string& key, const std::string& what) const {
  throw InputError(file_, line_of(key), qualified(key) + ": " + what);
}

void TomlFields::read(const std::string& key, double& out) {
  const toml::node* n = find(key);
  if (!n) return;
  if (const auto v = n->value<double>(); v && (n->is_floating_point() || n->is_integer())) {
    if (!std::isfinite(*v)) fail(key, "must be a finite number");
    out = *v;
    return;
  }
  fail(key, "expected a number");
}

void TomlFields::read(const std::string& key, std::optional<double>& out) {
  double v = 0;
  if (!table_.get(key)) {
    known_.insert(key);
    return;
  }
  read(key, v);
  out = v;
}

void TomlFields::read(const std::string& key, int& out) {
  const toml::node* n = find(key);
  if (!n) return;
  if (!n->is_integer()) fail(key, "expected an integer");
  const auto v = n->value<std::int64_t>().value_or(0);
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) fail(key, "out of range");
  out = static_cast<int>(v);
}

void TomlFields::read(const std::string& key, bool& out) {
  const toml::node* n = find(key);
  if (!n) return;
  if (!n->is_boolean()) fail(key, "expected true or false");
  out = n->value<bool>().value_or(out);
}

void TomlFields::read(const std::string& key, std::string& out) {
  const toml::node* n = find(key);
  if (!n) return;
  if (!n->is_string()) fail(key, "expected a string");
  out = n->value<std::string>().value_or(out);
}

const toml::table* TomlFields::subtable(const std::string& key) {
  const toml::node* n = find(key);
  if (!n) return nullptr;
  if (!n->is_table()) fail(key, "expected a table");
  return n->as_table();
}

void TomlFields::reject_unknown() const {
  for (const auto& [k, v] : table_) {
    const std::string key(k.str());
    if (!known_.count(key))
      throw InputError(
          file_, static_cast<int>(k.source().begin.line ? k.source().begin.line : v.source().begin.line),
          qualified(key) + ": unknown key");
  }
}

}  // namespace probeless
