// Quadrature (A/B, optional index) decoding from edge events, 4x: every edge
// of either line is one count. Forward is A leading B:
//
//   (A, B): 00 -> 10 -> 11 -> 01 -> 00   = +4 counts
//
// Debounce: a change of a line's level is accepted only once the line has
// kept the new level for debounce_ns (judged at the next edge of any line, or
// at settle()); a glitch that returns within that time is counted as a
// bounce and changes nothing.
//
// Missed edges: edge events carry the line's new level, so a lost event
// shows as a line reporting the level it already has (a rise after a rise:
// the fall between, and one more edge, were missed). Each such event counts
// two missed edges and makes the position uncertain until the next index
// pulse re-zeroes it.
//
// Index: when index_count is set, the count at the index pulse's rising edge
// must be index_count modulo counts_per_rev; the count is set to it (a
// disagreement of more than one count is an index error: counts were lost).
//
// Degrees: offset_deg + direction * count * 360 / counts_per_rev, wrapped to
// [-180, 180). offset_deg is the calibrated angle at count 0.
#pragma once

#include <cstdint>
#include <optional>

namespace probeless::drivers {

enum class EncoderLine { A = 0, B = 1, Index = 2 };

struct EdgeEvent {
  std::int64_t t_ns = 0;  // monotonic time of the edge
  EncoderLine line = EncoderLine::A;
  bool rising = true;  // the line's level after the edge
};

struct QuadratureConfig {
  std::int64_t counts_per_rev = 4096;  // 4 x the encoder's lines per revolution
  std::int64_t debounce_ns = 0;
  double offset_deg = 0;
  int direction = 1;  // +1, or -1 when the encoder turns the other way round
  std::optional<std::int64_t> index_count;
};

// offset_deg + direction * count * 360 / counts_per_rev, wrapped to [-180, 180).
double count_to_degrees(std::int64_t count, const QuadratureConfig& config);

class QuadratureDecoder {
 public:
  explicit QuadratureDecoder(QuadratureConfig config, bool initial_a = false, bool initial_b = false);

  void on_edge(const EdgeEvent& edge);
  // Applies level changes that have been stable for debounce_ns by `t_ns`.
  void settle(std::int64_t t_ns);

  std::int64_t count() const { return count_; }
  double degrees() const;
  bool certain() const { return certain_; }
  std::uint64_t bounces() const { return bounces_; }
  std::uint64_t missed_edges() const { return missed_; }
  std::uint64_t index_errors() const { return index_errors_; }
  std::optional<std::int64_t> last_change_ns() const { return last_change_ns_; }

 private:
  struct Line {
    bool stable = false;     // the accepted level
    bool raw = false;        // the latest reported level
    std::int64_t raw_t = 0;  // when it was reported
    bool pending = false;    // raw differs from stable, waiting for debounce
    bool seen = false;       // an edge has been reported
  };
  void accept(int line, std::int64_t t_ns);
  void on_index(const EdgeEvent& edge);

  QuadratureConfig config_;
  Line lines_[2];
  bool index_level_ = false;
  std::int64_t count_ = 0;
  bool certain_ = true;
  std::uint64_t bounces_ = 0, missed_ = 0, index_errors_ = 0;
  std::optional<std::int64_t> last_change_ns_;
};

// A hardware counter of `bits` bits (a USB encoder's register) as an
// unwrapped count, assuming it moves less than half its range between two
// readings.
class CounterUnwrapper {
 public:
  explicit CounterUnwrapper(int bits);
  std::int64_t update(std::uint64_t raw);

 private:
  std::uint64_t mask_;
  std::optional<std::uint64_t> last_;
  std::int64_t total_ = 0;
};

}  // namespace probeless::drivers
