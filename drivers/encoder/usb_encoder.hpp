// Pan and tilt from a USB counter device (usb_counter_report.hpp): an
// AngleSource fed by a UsbTransport on its own thread.
//
// The device's state follows the bus: Absent (not plugged in, or unusable)
// -> Present (Arrived: open, reports follow) -> Absent (Left) -> Present ...
// While absent both axes are absent. At each arrival the counters are taken
// afresh (the device may have restarted: its counters are absolute, and its
// referenced flags say whether they can be trusted); until the first report
// after an arrival the axes are absent.
#pragma once

#include "encoder/quadrature_decoder.hpp"
#include "encoder/usb_counter_report.hpp"
#include "encoder/usb_transport.hpp"
#include "probeless/angle_history.hpp"
#include "probeless/frame_source.hpp"

#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

namespace probeless::drivers {

struct UsbCounterAxis {
  unsigned counter = 0;    // which counter of the report
  QuadratureConfig scale;  // counts_per_rev, offset_deg, direction
};

enum class UsbDeviceState { Absent, Present };

struct UsbEncoderStats {
  std::uint64_t arrivals = 0, departures = 0;
  std::uint64_t reports = 0;
  std::uint64_t bad_reports = 0;   // could not be parsed, or lack a configured counter
  std::uint64_t lost_reports = 0;  // gaps in the sequence numbers
};

class UsbEncoderAngles : public AngleSource {
 public:
  UsbEncoderAngles(std::unique_ptr<UsbTransport> transport, std::optional<UsbCounterAxis> pan,
                   std::optional<UsbCounterAxis> tilt, std::chrono::nanoseconds hold, SourceLogFn log);
  ~UsbEncoderAngles() override;

  std::optional<AngleSample> latest() const override;
  std::optional<AngleSample> at(TimePoint t) const override;
  std::string describe() const override;
  UsbDeviceState state() const { return state_; }
  UsbEncoderStats stats() const;

 private:
  void run();
  void handle(const UsbEvent& event);
  void on_report(const UsbEvent& event);
  std::optional<double> axis_angle(const std::optional<UsbCounterAxis>& axis, const CounterReport& report,
                                   std::optional<CounterUnwrapper>& unwrapper);
  void log(SourceLogLevel level, const std::string& message);

  std::unique_ptr<UsbTransport> transport_;
  std::optional<UsbCounterAxis> pan_, tilt_;
  std::chrono::nanoseconds hold_;
  SourceLogFn log_;
  std::atomic<UsbDeviceState> state_{UsbDeviceState::Absent};
  // The reader thread's own: unwrappers per axis (reset at each arrival),
  // the last sequence number and the last message logged.
  std::optional<CounterUnwrapper> pan_counts_, tilt_counts_;
  std::optional<std::uint16_t> last_sequence_;
  std::string last_message_;
  mutable std::mutex mutex_;  // guards history_ and stats_
  AngleHistory history_;
  UsbEncoderStats stats_;
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace probeless::drivers
