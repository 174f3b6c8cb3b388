// Where an encoder's edge events come from: GPIO lines through libgpiod
// (gpiod_edge_reader.hpp), or a test's script. The boundary to the OS.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace probeless::drivers {

struct LineEdge {
  unsigned offset = 0;    // the GPIO line
  bool rising = true;     // its level after the edge
  std::int64_t t_ns = 0;  // CLOCK_MONOTONIC
};

class EdgeReader {
 public:
  virtual ~EdgeReader() = default;
  // The lines' levels when reading started, by line offset.
  virtual std::map<unsigned, bool> initial_levels() const = 0;
  // Edges in time order; empty after `timeout` without one.
  virtual std::vector<LineEdge> wait(std::chrono::milliseconds timeout) = 0;
  virtual std::string describe() const = 0;
};

}  // namespace probeless::drivers
