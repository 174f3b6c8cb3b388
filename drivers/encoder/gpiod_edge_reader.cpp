#include "encoder/gpiod_edge_reader.hpp"

#include <gpiod.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace probeless::drivers {
namespace {

constexpr const char* kConsumer = "probelessd";
constexpr int kEventsPerRead = 64;

std::runtime_error gpio_error(const std::string& what) {
  return std::runtime_error(what + ": " + std::strerror(errno));
}

}  // namespace

GpiodEdgeReader::GpiodEdgeReader(const std::string& chip, const std::vector<unsigned>& offsets)
    : chip_name_(chip) {
  chip_ = gpiod_chip_open_lookup(chip.c_str());
  if (!chip_) throw gpio_error("GPIO chip " + chip);
  for (unsigned offset : offsets) {
    gpiod_line* line = gpiod_chip_get_line(chip_, offset);
    const std::string name = "GPIO chip " + chip + " line " + std::to_string(offset);
    if (!line) {
      gpiod_chip_close(chip_);
      throw gpio_error(name);
    }
    if (gpiod_line_request_both_edges_events(line, kConsumer) != 0) {
      gpiod_chip_close(chip_);  // releases the lines requested so far
      throw gpio_error(name + " (in use by " + (gpiod_line_consumer(line) ? gpiod_line_consumer(line) : "?") +
                       ")");
    }
    lines_.push_back(line);
    initial_[offset] = gpiod_line_get_value(line) == 1;
  }
}

GpiodEdgeReader::~GpiodEdgeReader() { gpiod_chip_close(chip_); }

std::string GpiodEdgeReader::describe() const { return "gpio " + chip_name_; }

std::vector<LineEdge> GpiodEdgeReader::wait(std::chrono::milliseconds timeout) {
  gpiod_line_bulk bulk, ready;
  gpiod_line_bulk_init(&bulk);
  for (gpiod_line* l : lines_) gpiod_line_bulk_add(&bulk, l);
  const timespec ts{static_cast<time_t>(timeout.count() / 1000),
                    static_cast<long>(timeout.count() % 1000) * 1000000};
  const int r = gpiod_line_event_wait_bulk(&bulk, &ts, &ready);
  if (r < 0) throw gpio_error("GPIO chip " + chip_name_ + ": waiting for edges");
  std::vector<LineEdge> edges;
  if (r == 0) return edges;
  gpiod_line_event events[kEventsPerRead];
  for (unsigned i = 0; i < gpiod_line_bulk_num_lines(&ready); ++i) {
    gpiod_line* line = gpiod_line_bulk_get_line(&ready, i);
    const int n = gpiod_line_event_read_multiple(line, events, kEventsPerRead);
    if (n < 0) throw gpio_error("GPIO chip " + chip_name_ + ": reading edges");
    for (int k = 0; k < n; ++k)
      edges.push_back(
          {gpiod_line_offset(line), events[k].event_type == GPIOD_LINE_EVENT_RISING_EDGE,
           static_cast<std::int64_t>(events[k].ts.tv_sec) * 1'000'000'000 + events[k].ts.tv_nsec});
  }
  std::stable_sort(edges.begin(), edges.end(),
                   [](const LineEdge& a, const LineEdge& b) { return a.t_ns < b.t_ns; });
  return edges;
}

}  // namespace probeless::drivers
