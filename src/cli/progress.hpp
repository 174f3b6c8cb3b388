// A progress bar on stderr, drawn only when stderr is a terminal (so logs and
// pipes stay clean).
#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace probeless::cli {

class ProgressBar {
 public:
  ProgressBar(std::string label, std::size_t total);
  ~ProgressBar();
  void update(std::size_t done);
  void finish();

 private:
  std::string label_;
  std::size_t total_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace probeless::cli
