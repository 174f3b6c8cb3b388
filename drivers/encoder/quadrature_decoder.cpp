#include "encoder/quadrature_decoder.hpp"

#include <cmath>
#include <stdexcept>

namespace probeless::drivers {
namespace {

// Position in the Gray cycle 00 -> 10 -> 11 -> 01 of the state (A, B).
int phase(bool a, bool b) {
  if (!a && !b) return 0;
  if (a && !b) return 1;
  if (a && b) return 2;
  return 3;
}

}  // namespace

QuadratureDecoder::QuadratureDecoder(QuadratureConfig config, bool initial_a, bool initial_b)
    : config_(config) {
  if (config_.counts_per_rev <= 0) throw std::invalid_argument("counts_per_rev must be > 0");
  if (config_.direction != 1 && config_.direction != -1)
    throw std::invalid_argument("direction must be 1 or -1");
  lines_[0].stable = lines_[0].raw = initial_a;
  lines_[1].stable = lines_[1].raw = initial_b;
}

void QuadratureDecoder::on_edge(const EdgeEvent& edge) {
  settle(edge.t_ns);
  if (edge.line == EncoderLine::Index) {
    on_index(edge);
    return;
  }
  Line& l = lines_[static_cast<int>(edge.line)];
  if (edge.rising == l.raw) {
    // The line reports the level it already has: the opposite edge, and the
    // count it carried, never reached us.
    missed_ += 2;
    certain_ = false;
    return;
  }
  if (l.seen && edge.t_ns - l.raw_t < config_.debounce_ns) ++bounces_;
  l.seen = true;
  l.raw = edge.rising;
  l.raw_t = edge.t_ns;
  l.pending = l.raw != l.stable;
  if (config_.debounce_ns == 0) settle(edge.t_ns);
}

void QuadratureDecoder::settle(std::int64_t t_ns) {
  // Apply the stable changes in the order they happened (one line at a time,
  // so each step of the Gray cycle is a single count).
  for (;;) {
    int next = -1;
    for (int i = 0; i < 2; ++i)
      if (lines_[i].pending && t_ns - lines_[i].raw_t >= config_.debounce_ns &&
          (next < 0 || lines_[i].raw_t < lines_[next].raw_t))
        next = i;
    if (next < 0) return;
    accept(next, lines_[next].raw_t);
  }
}

void QuadratureDecoder::accept(int line, std::int64_t t_ns) {
  const int before = phase(lines_[0].stable, lines_[1].stable);
  lines_[line].stable = lines_[line].raw;
  lines_[line].pending = false;
  const int after = phase(lines_[0].stable, lines_[1].stable);
  // One line changed, so the phase moved by one step either way.
  count_ += ((after - before + 4) % 4) == 1 ? 1 : -1;
  last_change_ns_ = t_ns;
}

void QuadratureDecoder::on_index(const EdgeEvent& edge) {
  const bool rise = edge.rising && !index_level_;
  index_level_ = edge.rising;
  if (!rise || !config_.index_count) return;
  const std::int64_t cpr = config_.counts_per_rev;
  // The nearest count that is index_count modulo one revolution.
  const std::int64_t offset = ((*config_.index_count - count_) % cpr + cpr) % cpr;
  const std::int64_t correction = offset > cpr / 2 ? offset - cpr : offset;
  if (std::llabs(correction) > 1) ++index_errors_;
  count_ += correction;
  certain_ = true;
}

double count_to_degrees(std::int64_t count, const QuadratureConfig& config) {
  const double turns =
      static_cast<double>(config.direction * count) / static_cast<double>(config.counts_per_rev);
  const double deg = config.offset_deg + 360.0 * turns;
  return deg - 360.0 * std::floor((deg + 180.0) / 360.0);
}

double QuadratureDecoder::degrees() const { return count_to_degrees(count_, config_); }

CounterUnwrapper::CounterUnwrapper(int bits) {
  if (bits < 2 || bits > 63) throw std::invalid_argument("counter bits must be from 2 to 63");
  mask_ = (std::uint64_t{1} << bits) - 1;
}

std::int64_t CounterUnwrapper::update(std::uint64_t raw) {
  raw &= mask_;
  if (last_) {
    const std::uint64_t forward = (raw - *last_) & mask_;
    const auto half = (mask_ >> 1) + 1;
    total_ += forward < half ? static_cast<std::int64_t>(forward)
                             : -static_cast<std::int64_t>((mask_ + 1) - forward);
  } else {
    total_ = static_cast<std::int64_t>(raw);
  }
  last_ = raw;
  return total_;
}

}  // namespace probeless::drivers
