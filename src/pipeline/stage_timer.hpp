// Internal: wall-clock milliseconds of one stage, added to the frame's
// timings under the stage's name when the timer goes out of scope.
#pragma once

#include "probeless/pipeline.hpp"

#include <chrono>
#include <string>

namespace probeless {

class StageTimer {
 public:
  StageTimer(StageTimings& timings, std::string stage)
      : timings_(timings), stage_(std::move(stage)), start_(Clock::now()) {}
  ~StageTimer() {
    timings_[stage_] += std::chrono::duration<double, std::milli>(Clock::now() - start_).count();
  }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  using Clock = std::chrono::steady_clock;
  StageTimings& timings_;
  std::string stage_;
  Clock::time_point start_;
};

}  // namespace probeless
