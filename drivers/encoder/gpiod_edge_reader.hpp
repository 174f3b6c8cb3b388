// Edge events of GPIO lines through libgpiod (v1 API, 1.6): both edges of
// each requested line, kernel-timestamped.
#pragma once

#include "encoder/edge_reader.hpp"

struct gpiod_chip;
struct gpiod_line;

namespace probeless::drivers {

class GpiodEdgeReader : public EdgeReader {
 public:
  // chip: "gpiochip0", "/dev/gpiochip0", a label or a number. Throws
  // std::runtime_error naming the chip and line when they cannot be had.
  GpiodEdgeReader(const std::string& chip, const std::vector<unsigned>& offsets);
  ~GpiodEdgeReader() override;
  GpiodEdgeReader(const GpiodEdgeReader&) = delete;
  GpiodEdgeReader& operator=(const GpiodEdgeReader&) = delete;

  std::map<unsigned, bool> initial_levels() const override { return initial_; }
  std::vector<LineEdge> wait(std::chrono::milliseconds timeout) override;
  std::string describe() const override;

 private:
  std::string chip_name_;
  gpiod_chip* chip_ = nullptr;
  std::vector<gpiod_line*> lines_;
  std::map<unsigned, bool> initial_;
};

}  // namespace probeless::drivers
