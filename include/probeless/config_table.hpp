// Typed, checked access to one TOML table of the config: every read names the
// file, line and key on error, and unknown_keys_are_errors() rejects whatever
// was not read (typos). Every stage's config and every source back end's
// [source.<kind>] table are read through it.
#pragma once

#include "probeless/error.hpp"

#include <toml++/toml.h>

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <variant>
#include <vector>

namespace probeless {

class ConfigTable {
 public:
  // `table` may be null (section absent: every read keeps its default).
  ConfigTable(const toml::table* table, std::string section, std::string file);

  void read(const std::string& key, std::string& out);
  void read(const std::string& key, bool& out);
  void read(const std::string& key, double& out, double min, double max);
  void read(const std::string& key, std::int64_t& out, std::int64_t min, std::int64_t max);
  // A string or a number; nullopt when absent.
  std::optional<std::variant<double, std::string>> read_number_or_string(const std::string& key);
  std::optional<double> read_optional(const std::string& key, double min, double max);
  // A string or an array of strings (a single string becomes a list of one).
  void read(const std::string& key, std::vector<std::string>& out);
  // A sub-table ([section.key]); null when absent, an error when `key` is not a table.
  const toml::table* read_table(const std::string& key);
  // After all reads: any key not read is an error.
  void unknown_keys_are_errors() const;

  // An InputError at `key`'s line (or the section's when the key is absent).
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;

 private:
  const toml::node* find(const std::string& key);
  int line_of(const toml::node* node) const;

  const toml::table* table_;
  std::string section_, file_;
  std::set<std::string> read_;
};

}  // namespace probeless
