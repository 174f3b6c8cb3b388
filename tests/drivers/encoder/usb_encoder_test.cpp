#include "encoder/usb_encoder.hpp"
#include "drivers/encoder/fake_usb_transport.hpp"

#include <gtest/gtest.h>

namespace probeless::drivers {
namespace {

using std::chrono::milliseconds;
using Kind = UsbEvent::Kind;
using test::FakeUsbTransport;

const TimePoint t0 = TimePoint(std::chrono::seconds(1'800'000'000));

UsbEvent event(Kind kind, int ms, std::string detail = "") {
  return UsbEvent{kind, {}, t0 + milliseconds(ms), detail};
}

// A report of 16-bit counters, all referenced unless `referenced` says otherwise.
UsbEvent report(int ms, std::uint16_t sequence, std::vector<std::uint32_t> counters,
                std::vector<bool> referenced = {}) {
  if (referenced.empty()) referenced.assign(counters.size(), true);
  UsbEvent e = event(Kind::Report, ms);
  e.data = encode_counter_report(CounterReport{16, sequence, std::move(counters), std::move(referenced)});
  return e;
}

struct Harness {
  FakeUsbTransport* bus = nullptr;
  std::vector<std::string> messages;
  std::unique_ptr<UsbEncoderAngles> angles;
};

// Pan on counter 0 (400 counts a turn: 0.9 degrees a count), tilt on counter 1
// (direction -1, offset 10 degrees).
std::unique_ptr<Harness> make_rig() {
  auto rig = std::make_unique<Harness>();
  auto bus = std::make_unique<FakeUsbTransport>();
  rig->bus = bus.get();
  QuadratureConfig pan, tilt;
  pan.counts_per_rev = tilt.counts_per_rev = 400;
  tilt.direction = -1;
  tilt.offset_deg = 10;
  rig->angles = std::make_unique<UsbEncoderAngles>(
      std::move(bus), UsbCounterAxis{0, pan}, UsbCounterAxis{1, tilt}, milliseconds(100),
      [r = rig.get()](SourceLogLevel, const std::string& m) { r->messages.push_back(m); });
  return rig;
}

TEST(UsbEncoderAngles, AbsentUntilTheDeviceArrivesAndReports) {
  auto rig = make_rig();
  rig->bus->drain();
  EXPECT_EQ(rig->angles->state(), UsbDeviceState::Absent);
  EXPECT_FALSE(rig->angles->latest());
  rig->bus->push(event(Kind::Arrived, 0, "bus 1 device 4"));
  rig->bus->drain();
  EXPECT_EQ(rig->angles->state(), UsbDeviceState::Present);
  EXPECT_FALSE(rig->angles->at(t0 + milliseconds(5))->pan_deg);  // no report yet
  rig->bus->push(report(10, 7, {40, 20}));
  rig->bus->push(report(20, 8, {60, 20}));
  rig->bus->drain();
  const auto s = rig->angles->at(t0 + milliseconds(15));
  ASSERT_TRUE(s && s->pan_deg && s->tilt_deg);
  EXPECT_NEAR(*s->pan_deg, 45.0, 1e-9);  // half way from 36 to 54
  EXPECT_NEAR(*s->tilt_deg, -8.0, 1e-9);
  EXPECT_EQ(rig->angles->stats().reports, 2u);
  EXPECT_EQ(rig->angles->stats().arrivals, 1u);
  ASSERT_FALSE(rig->messages.empty());
  EXPECT_NE(rig->messages[0].find("connected (bus 1 device 4)"), std::string::npos) << rig->messages[0];
}

TEST(UsbEncoderAngles, CountersAreUnwrappedAcrossTheirRange) {
  auto rig = make_rig();
  rig->bus->push(event(Kind::Arrived, 0));
  rig->bus->push(report(10, 0, {65530, 3}));  // pan at -6 counts (16 bits), tilt at 3
  rig->bus->push(report(20, 1, {4, 65535}));  // pan +10 counts across the wrap, tilt -4 counts
  rig->bus->drain();
  const auto s = rig->angles->latest();
  ASSERT_TRUE(s && s->pan_deg && s->tilt_deg);
  // 65530 + 10 = 65540 counts = 163.85 turns -> 0.85 turn = 306 degrees = -54 in [-180, 180).
  EXPECT_NEAR(*s->pan_deg, -54.0, 1e-9);
  EXPECT_NEAR(*s->tilt_deg, 10.0 + 0.9 * 1, 1e-9);  // 3 - 4 = -1 counts, direction -1
  EXPECT_EQ(rig->angles->stats().lost_reports, 0u);
}

TEST(UsbEncoderAngles, AnUnreferencedCounterGivesNoAngle) {
  auto rig = make_rig();
  rig->bus->push(event(Kind::Arrived, 0));
  rig->bus->push(report(10, 0, {100, 100}, {false, true}));
  rig->bus->drain();
  EXPECT_FALSE(rig->angles->latest()->pan_deg);
  EXPECT_TRUE(rig->angles->latest()->tilt_deg);
  rig->bus->push(report(20, 1, {100, 100}, {true, true}));  // its index pulse came
  rig->bus->drain();
  EXPECT_NEAR(*rig->angles->latest()->pan_deg, 90.0, 1e-9);
}

TEST(UsbEncoderAngles, UnpluggedAndPluggedInAgainIsPickedUpWithItsNewCounts) {
  auto rig = make_rig();
  rig->bus->push(event(Kind::Arrived, 0));
  rig->bus->push(report(10, 0, {100, 0}));
  rig->bus->push(event(Kind::Left, 20, "unplugged"));
  rig->bus->drain();
  EXPECT_EQ(rig->angles->state(), UsbDeviceState::Absent);
  EXPECT_FALSE(rig->angles->at(t0 + milliseconds(25))->pan_deg);
  EXPECT_FALSE(rig->angles->at(t0 + milliseconds(15))->pan_deg);  // between a reading and the loss
  // Plugged in again: the device restarted, its counter at 30000 (a jump no
  // unwrapping across the gap could tell from a wrap).
  rig->bus->push(event(Kind::Arrived, 1000));
  rig->bus->push(report(1010, 0, {30000 + 200, 0}));
  rig->bus->drain();
  EXPECT_EQ(rig->angles->state(), UsbDeviceState::Present);
  EXPECT_NEAR(*rig->angles->latest()->pan_deg, -180.0, 1e-9);  // 30200 counts = 75.5 turns
  const UsbEncoderStats st = rig->angles->stats();
  EXPECT_EQ(st.arrivals, 2u);
  EXPECT_EQ(st.departures, 1u);
  bool logged_loss = false;
  for (const std::string& m : rig->messages)
    logged_loss |= m.find("disconnected (unplugged)") != std::string::npos;
  EXPECT_TRUE(logged_loss);
}

TEST(UsbEncoderAngles, LostAndBadReportsAreCountedAndABadOneLoggedOnce) {
  auto rig = make_rig();
  rig->bus->push(event(Kind::Arrived, 0));
  rig->bus->push(report(10, 65534, {0, 0}));
  rig->bus->push(report(20, 1, {0, 0}));  // 65535 and 0 never came
  UsbEvent bad = event(Kind::Report, 30);
  bad.data = {0x50, 1, 2};
  rig->bus->push(bad);
  rig->bus->push(bad);
  rig->bus->push(report(40, 2, {5}));  // only one counter: tilt's counter 1 is missing
  rig->bus->drain();
  const UsbEncoderStats st = rig->angles->stats();
  EXPECT_EQ(st.lost_reports, 2u);
  EXPECT_EQ(st.bad_reports, 3u);
  int shorter = 0, missing = 0;
  for (const std::string& m : rig->messages) {
    shorter += m.find("shorter than its 8-byte header") != std::string::npos;
    missing += m.find("usb_counter 1 configured, the device reports 1 counters") != std::string::npos;
  }
  EXPECT_EQ(shorter, 1);
  EXPECT_EQ(missing, 1);
  EXPECT_NEAR(*rig->angles->latest()->pan_deg, 4.5, 1e-9);
  EXPECT_FALSE(rig->angles->latest()->tilt_deg);
}

TEST(UsbEncoderAngles, ADeviceThatCannotBeUsedStaysAbsentAndSaysWhy) {
  auto rig = make_rig();
  rig->bus->push(event(Kind::Unusable, 0, "cannot open bus 1 device 4: LIBUSB_ERROR_ACCESS"));
  rig->bus->drain();
  EXPECT_EQ(rig->angles->state(), UsbDeviceState::Absent);
  ASSERT_EQ(rig->messages.size(), 1u);
  EXPECT_NE(rig->messages[0].find("unusable (cannot open bus 1 device 4: LIBUSB_ERROR_ACCESS)"),
            std::string::npos);
}

}  // namespace
}  // namespace probeless::drivers
