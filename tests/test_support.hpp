// Helpers shared by the tests: temporary directories, the shared demo data.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include "build_paths.hpp"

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
  const std::filesystem::path p = probeless::test::source_dir() / ".." / "shared" / "data" / "courtyard-demo";
  return std::filesystem::exists(p / "recording.json") ? p : std::filesystem::path{};
}

// Tests on the shared recordings skip when they are absent, except where
// PROBELESS_REQUIRE_SHARED=1 (the CI sets it): there an absent recording fails
// the test, so a run cannot pass by skipping.
inline bool shared_data_required() {
  const char* v = std::getenv("PROBELESS_REQUIRE_SHARED");
  return v != nullptr && std::string(v) == "1";
}

#define PROBELESS_SKIP_WITHOUT_SHARED(what)                                \
  if (::probeless::test::shared_data_required()) {                         \
    GTEST_FAIL() << what << " not present and PROBELESS_REQUIRE_SHARED=1"; \
  } else                                                                   \
    GTEST_SKIP() << what << " not present"

#define PROBELESS_REQUIRE_DEMO(var)                                 \
  const auto var = ::probeless::test::courtyard_demo();             \
  if (var.empty()) {                                                \
    PROBELESS_SKIP_WITHOUT_SHARED("../shared/data/courtyard-demo"); \
  } else                                                            \
    (void)0

}  // namespace probeless::test
