// Helpers shared by the tests: temporary directories, the shared demo data.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>

namespace probeless::test {

// A fresh directory under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("probeless-test-" + std::to_string(rd()) + "-" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// The path-traced demo recording beside the repository (../shared/data/courtyard-demo),
// or empty when this checkout has no shared/ folder beside it.
inline std::filesystem::path courtyard_demo() {
  const std::filesystem::path p =
      std::filesystem::path(PROBELESS_SOURCE_DIR) / ".." / "shared" / "data" / "courtyard-demo";
  return std::filesystem::exists(p / "recording.json") ? p : std::filesystem::path{};
}

#define PROBELESS_REQUIRE_DEMO(var)                     \
  const auto var = ::probeless::test::courtyard_demo(); \
  if (var.empty()) GTEST_SKIP() << "../shared/data/courtyard-demo not present"

}  // namespace probeless::test
