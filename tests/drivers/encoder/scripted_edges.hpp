// Edge events handed over by a test, as the kernel would deliver them, and
// the edges of a forward quadrature movement.
#pragma once

#include "encoder/edge_reader.hpp"
#include "scripted_events.hpp"

namespace probeless::drivers::test {

// Edges handed over by the test, as the kernel would deliver them.
class ScriptedEdges : public EdgeReader {
 public:
  explicit ScriptedEdges(std::map<unsigned, bool> levels) : levels_(std::move(levels)) {}
  std::map<unsigned, bool> initial_levels() const override { return levels_; }
  std::vector<LineEdge> wait(std::chrono::milliseconds timeout) override { return edges_.wait(timeout); }
  std::string describe() const override { return "script"; }

  void push(std::vector<LineEdge> edges) { edges_.push(std::move(edges)); }
  // Returns once the reader has taken everything pushed and read again.
  void drain() { edges_.drain(); }

 private:
  std::map<unsigned, bool> levels_;
  ScriptedEvents<LineEdge> edges_;
};

// Edges for `steps` forward counts on lines a, b starting from (0, 0).
inline std::vector<LineEdge> forward(unsigned a, unsigned b, int steps, std::int64_t t0,
                                     std::int64_t step_ns = 1000) {
  std::vector<LineEdge> e;
  bool la = false, lb = false;
  for (int i = 0; i < steps; ++i) {
    const bool move_a = i % 2 == 0;  // 00 -> 10 -> 11 -> 01 -> 00
    bool& l = move_a ? la : lb;
    l = !l;
    e.push_back({move_a ? a : b, l, t0 + i * step_ns});
  }
  return e;
}

}  // namespace probeless::drivers::test
