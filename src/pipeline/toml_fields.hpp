// Internal: typed, checked reads of toml++ tables. Every key read is recorded,
// so the keys left over at the end are the unknown ones (typos), which are
// errors naming file, line and key.
#pragma once

#include "probeless/error.hpp"

#include <toml++/toml.h>

#include <optional>
#include <set>
#include <string>

namespace probeless {

class TomlFields {
 public:
  TomlFields(const toml::table& table, std::string file, std::string path)
      : table_(table), file_(std::move(file)), path_(std::move(path)) {}

  // Sets `out` when the key is present; a present key of the wrong type throws.
  void read(const std::string& key, double& out);
  void read(const std::string& key, int& out);
  void read(const std::string& key, bool& out);
  void read(const std::string& key, std::string& out);
  void read(const std::string& key, std::optional<double>& out);

  // The sub-table `key`, if present (a non-table value throws).
  const toml::table* subtable(const std::string& key);

  // Throws for the first key that was never read.
  void reject_unknown() const;

  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  int line_of(const std::string& key) const;
  std::string qualified(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

 private:
  const toml::node* find(const std::string& key);
  const toml::table& table_;
  std::string file_;
  std::string path_;
  std::set<std::string> known_;
};

}  // namespace probeless
