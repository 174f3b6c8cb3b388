// Edge events handed over by a test, as the kernel would deliver them, and
// the edges of a forward quadrature movement.
#pragma once

#include "encoder/edge_reader.hpp"

#include <condition_variable>
#include <deque>
#include <mutex>

namespace probeless::drivers::test {

// Edges handed over by the test, as the kernel would deliver them.
class ScriptedEdges : public EdgeReader {
 public:
  explicit ScriptedEdges(std::map<unsigned, bool> levels) : levels_(std::move(levels)) {}
  std::map<unsigned, bool> initial_levels() const override { return levels_; }
  std::vector<LineEdge> wait(std::chrono::milliseconds timeout) override {
    std::unique_lock lock(mutex_);
    cv_.wait_for(lock, timeout, [&] { return !pending_.empty(); });
    std::vector<LineEdge> out(pending_.begin(), pending_.end());
    pending_.clear();
    ++waits_;
    waited_.notify_all();
    return out;
  }
  std::string describe() const override { return "script"; }

  void push(std::vector<LineEdge> edges) {
    std::lock_guard lock(mutex_);
    pending_.insert(pending_.end(), edges.begin(), edges.end());
    cv_.notify_all();
  }
  // Returns once the reader has taken everything pushed and read again.
  void drain() {
    std::unique_lock lock(mutex_);
    const int target = waits_ + 2;
    waited_.wait(lock, [&] { return waits_ >= target && pending_.empty(); });
  }

 private:
  std::map<unsigned, bool> levels_;
  std::mutex mutex_;
  std::condition_variable cv_, waited_;
  std::deque<LineEdge> pending_;
  int waits_ = 0;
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
