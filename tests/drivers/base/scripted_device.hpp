// A DeviceSource whose device follows a script: how many open attempts fail,
// how many frames each connection delivers, and what ends it (loss or stall).
#pragma once

#include "probeless/frame_source.hpp"

#include <chrono>
#include <deque>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace probeless::test {

struct Connection {
  int failed_opens = 0;  // DeviceLost from open_device before this connection opens
  int frames = 0;        // then this many frames
  bool stall = false;    // then silence (read_device times out) instead of DeviceLost
  bool alive = false;    // while stalled, the device still answers (incomplete frames)
};

class ScriptedDevice : public DeviceSource {
 public:
  ScriptedDevice(std::deque<Connection> script, ReconnectPolicy policy)
      : DeviceSource(Rig{}, policy, [this](SourceLogLevel, const std::string& m) { messages.push_back(m); }),
        script_(std::move(script)) {}
  ~ScriptedDevice() override { close_if_open(); }

  std::string describe() const override { return "scripted"; }

  std::vector<std::chrono::steady_clock::time_point> open_attempts;
  std::vector<SourceState> state_at_open;
  std::vector<std::string> messages;
  int closes = 0;
  bool throw_config_error = false;

 protected:
  void open_device() override {
    open_attempts.push_back(std::chrono::steady_clock::now());
    state_at_open.push_back(state());
    if (throw_config_error) throw std::invalid_argument("unsupported pixel format");
    if (script_.empty()) throw DeviceLost("script ended");
    if (script_.front().failed_opens > 0) {
      --script_.front().failed_opens;
      throw DeviceLost("not plugged in");
    }
    left_ = script_.front().frames;
  }
  std::optional<Frame> read_device(std::chrono::milliseconds timeout) override {
    if (left_ > 0) {
      --left_;
      Frame f;
      f.device_timestamp_ns = ++device_ns_;
      return f;
    }
    const bool stall = script_.front().stall;
    if (stall) {
      std::this_thread::sleep_for(timeout);
      if (script_.front().alive) device_alive();
      return std::nullopt;
    }
    throw DeviceLost("cable pulled");
  }
  void close_device() noexcept override {
    ++closes;
    if (!script_.empty()) script_.pop_front();
  }

 private:
  std::deque<Connection> script_;
  int left_ = 0;
  std::int64_t device_ns_ = 0;
};

}  // namespace probeless::test
