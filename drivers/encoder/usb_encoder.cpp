#include "encoder/usb_encoder.hpp"

#include <stdexcept>

namespace probeless::drivers {

UsbEncoderAngles::UsbEncoderAngles(std::unique_ptr<UsbTransport> transport, std::optional<UsbCounterAxis> pan,
                                   std::optional<UsbCounterAxis> tilt, std::chrono::nanoseconds hold,
                                   SourceLogFn log)
    : transport_(std::move(transport)), pan_(pan), tilt_(tilt), hold_(hold), log_(std::move(log)) {
  for (const auto* axis : {&pan_, &tilt_})
    if (*axis && ((*axis)->scale.counts_per_rev <= 0 || std::abs((*axis)->scale.direction) != 1))
      throw std::invalid_argument("USB encoder: counts_per_rev must be > 0 and direction 1 or -1");
  thread_ = std::thread([this] { run(); });
}

UsbEncoderAngles::~UsbEncoderAngles() {
  stopping_ = true;
  thread_.join();
}

std::string UsbEncoderAngles::describe() const { return "USB counter " + transport_->describe(); }

UsbEncoderStats UsbEncoderAngles::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

std::optional<AngleSample> UsbEncoderAngles::latest() const {
  std::lock_guard lock(mutex_);
  return history_.latest();
}

std::optional<AngleSample> UsbEncoderAngles::at(TimePoint t) const {
  std::lock_guard lock(mutex_);
  return history_.at(t, hold_);
}

void UsbEncoderAngles::log(SourceLogLevel level, const std::string& message) {
  if (message == last_message_) return;  // once, not at every report
  last_message_ = message;
  if (log_) log_(level, describe() + ": " + message);
}

void UsbEncoderAngles::run() {
  while (!stopping_)
    for (const UsbEvent& e : transport_->wait(std::chrono::milliseconds(50))) handle(e);
}

void UsbEncoderAngles::handle(const UsbEvent& e) {
  switch (e.kind) {
    case UsbEvent::Kind::Arrived: {
      pan_counts_.reset();
      tilt_counts_.reset();
      last_sequence_.reset();
      state_ = UsbDeviceState::Present;
      std::lock_guard lock(mutex_);
      ++stats_.arrivals;
      history_.add(AngleSample{e.t, std::nullopt, std::nullopt});  // nothing known until its first report
      break;
    }
    case UsbEvent::Kind::Left: {
      state_ = UsbDeviceState::Absent;
      std::lock_guard lock(mutex_);
      ++stats_.departures;
      history_.add(AngleSample{e.t, std::nullopt, std::nullopt});
      break;
    }
    case UsbEvent::Kind::Unusable:
      state_ = UsbDeviceState::Absent;
      break;
    case UsbEvent::Kind::Report:
      on_report(e);
      return;
  }
  const char* what = e.kind == UsbEvent::Kind::Arrived ? "connected"
                     : e.kind == UsbEvent::Kind::Left  ? "disconnected"
                                                       : "unusable";
  log(e.kind == UsbEvent::Kind::Arrived ? SourceLogLevel::Info : SourceLogLevel::Warning,
      std::string(what) + (e.detail.empty() ? "" : " (" + e.detail + ")"));
}

std::optional<double> UsbEncoderAngles::axis_angle(const std::optional<UsbCounterAxis>& axis,
                                                   const CounterReport& report,
                                                   std::optional<CounterUnwrapper>& unwrapper) {
  if (!axis) return std::nullopt;
  if (axis->counter >= report.counters.size()) {
    log(SourceLogLevel::Error, "usb_counter " + std::to_string(axis->counter) +
                                   " configured, the device reports " +
                                   std::to_string(report.counters.size()) + " counters");
    std::lock_guard lock(mutex_);
    ++stats_.bad_reports;
    return std::nullopt;
  }
  if (!unwrapper) unwrapper.emplace(report.bits);
  const std::int64_t count = unwrapper->update(report.counters[axis->counter]);
  if (!report.referenced[axis->counter]) return std::nullopt;
  return count_to_degrees(count, axis->scale);
}

void UsbEncoderAngles::on_report(const UsbEvent& e) {
  CounterReport report;
  try {
    report = parse_counter_report(e.data.data(), e.data.size());
  } catch (const std::invalid_argument& error) {
    log(SourceLogLevel::Error, error.what());
    std::lock_guard lock(mutex_);
    ++stats_.bad_reports;
    return;
  }
  state_ = UsbDeviceState::Present;
  std::uint64_t lost = 0;
  if (last_sequence_) lost = static_cast<std::uint16_t>(report.sequence - *last_sequence_ - 1);
  last_sequence_ = report.sequence;
  AngleSample s{e.t, axis_angle(pan_, report, pan_counts_), axis_angle(tilt_, report, tilt_counts_)};
  std::lock_guard lock(mutex_);
  ++stats_.reports;
  stats_.lost_reports += lost;
  history_.add(s);
}

}  // namespace probeless::drivers
