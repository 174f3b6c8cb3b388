// Pan and tilt from quadrature encoders: an AngleSource fed by an EdgeReader
// on its own thread. An axis whose position is uncertain (missed edges, no
// index pulse since) reads as absent rather than wrong.
#pragma once

#include "encoder/edge_reader.hpp"
#include "encoder/quadrature_decoder.hpp"
#include "probeless/angle_history.hpp"
#include "probeless/frame_source.hpp"

#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

namespace probeless::drivers {

// A reader that reports at least every 50 ms leaves a frame's time at most
// that far past its last reading; a reader that stopped gives no angles.
constexpr std::chrono::nanoseconds kDefaultAngleHold = std::chrono::milliseconds(250);

struct EncoderAxis {
  unsigned line_a = 0, line_b = 1;
  std::optional<unsigned> line_index;
  QuadratureConfig decoder;
};

class EncoderAngles : public AngleSource {
 public:
  // `reader` delivers the lines of both axes; an absent axis is not read.
  // `hold`: how long after the last reading a frame still takes its angles.
  EncoderAngles(std::unique_ptr<EdgeReader> reader, std::optional<EncoderAxis> pan,
                std::optional<EncoderAxis> tilt, std::chrono::nanoseconds hold = kDefaultAngleHold);
  ~EncoderAngles() override;

  std::optional<AngleSample> latest() const override;
  std::optional<AngleSample> at(TimePoint t) const override;
  std::string describe() const override;
  std::uint64_t missed_edges() const;

 private:
  struct Axis {
    EncoderAxis wiring;
    QuadratureDecoder decoder;
  };
  void run();
  void feed(Axis& axis, const LineEdge& edge);
  AngleSample sample_at(TimePoint t) const;

  std::unique_ptr<EdgeReader> reader_;
  std::optional<Axis> pan_, tilt_;
  std::chrono::nanoseconds hold_;
  mutable std::mutex mutex_;  // guards the decoders and history_
  AngleHistory history_;
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace probeless::drivers
