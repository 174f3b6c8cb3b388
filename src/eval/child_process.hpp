// Internal: run a function in a forked child and get its JSON result and peak
// resident memory, so each benchmark run's memory is its own.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>

namespace probeless {

struct ChildResult {
  nlohmann::json value;
  double peak_rss_mb = 0;
};

// Runs body in a child process. An exception in the child comes back as a
// std::runtime_error with its message.
ChildResult run_in_child(const std::function<nlohmann::json()>& body);

}  // namespace probeless
