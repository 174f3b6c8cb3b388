// The source and binary trees of the build the tests and benchmarks belong to
// (defined in a file CMake generates, cmake/build_paths.cpp.in).
#pragma once

#include <filesystem>

namespace probeless::test {

// The repository root: tests run there, and ../shared/data lies beside it.
std::filesystem::path source_dir();
// The build tree: the CLI is src/cli/probeless, the daemon src/service/probelessd.
std::filesystem::path binary_dir();

}  // namespace probeless::test
