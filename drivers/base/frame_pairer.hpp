// Pairs the frames of two synchronised (hardware-triggered) cameras by device
// timestamp (Aravis pairs, two V4L2 devices).
//
// A left and a right frame pair when their timestamps differ by at most the
// tolerance, which must be less than half the frame interval, so that at most
// one frame of the other camera can qualify: a frame is paired with the
// matching one or with none, never with a neighbour. Timestamps increase on
// each side. A frame that can no longer pair (the other camera is already
// past it by more than the tolerance, or too many wait) is discarded and
// counted as unpaired.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <optional>
#include <utility>

namespace probeless::drivers {

enum class Side { Left = 0, Right = 1 };

// A two-camera back end's polling: how long one camera of a pair is asked
// before the other one's turn, and how many frames of one camera may wait for
// their mate before the oldest is discarded.
inline constexpr std::chrono::milliseconds kPairPoll{2};
inline constexpr std::size_t kMaxWaitingForMate = 4;

template <class T>
class FramePairer {
 public:
  FramePairer(std::int64_t tolerance_ns, std::size_t max_waiting)
      : tolerance_ns_(tolerance_ns), max_waiting_(max_waiting) {}

  // The completed (left, right) pair when `item` completes one.
  std::optional<std::pair<T, T>> push(Side side, std::int64_t timestamp_ns, T item) {
    auto& own = waiting_[static_cast<int>(side)];
    auto& other = waiting_[1 - static_cast<int>(side)];
    // The other side's frames older than this one by more than the tolerance
    // can pair with nothing that comes later on this side.
    while (!other.empty() && other.front().first < timestamp_ns - tolerance_ns_) {
      other.pop_front();
      ++unpaired_;
    }
    if (!other.empty() && std::llabs(other.front().first - timestamp_ns) <= tolerance_ns_) {
      T mate = std::move(other.front().second);
      other.pop_front();
      if (side == Side::Left) return std::make_pair(std::move(item), std::move(mate));
      return std::make_pair(std::move(mate), std::move(item));
    }
    own.emplace_back(timestamp_ns, std::move(item));
    while (own.size() > max_waiting_) {
      own.pop_front();
      ++unpaired_;
    }
    return std::nullopt;
  }

  // Forgets the waiting frames without counting them (the devices were reopened).
  void clear() {
    waiting_[0].clear();
    waiting_[1].clear();
  }
  std::uint64_t unpaired() const { return unpaired_; }
  std::size_t waiting(Side side) const { return waiting_[static_cast<int>(side)].size(); }

 private:
  std::int64_t tolerance_ns_;
  std::size_t max_waiting_;
  std::deque<std::pair<std::int64_t, T>> waiting_[2];
  std::uint64_t unpaired_ = 0;
};

}  // namespace probeless::drivers
