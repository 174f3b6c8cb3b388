// The interface every frame source implements: replay of a recording, and the
// live camera back ends under drivers/. The pipeline pulls frames from it on the
// capture thread.
#pragma once

#include "probeless/frame.hpp"
#include "probeless/rig.hpp"

#include <optional>
#include <string>

namespace probeless {

enum class SourceState { Streaming, Replay, Finished, Disconnected, Reconnecting };

const char* to_string(SourceState state);

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The rig the frames come from (intrinsics, pose at pan = tilt = 0, site).
  virtual const Rig& rig() const = 0;
  // Blocks until the next frame is available. nullopt when the source has
  // ended (replay finished) or is not delivering (see state()).
  virtual std::optional<Frame> next() = 0;
  virtual SourceState state() const = 0;
  // A short human-readable description ("replay /path", "v4l2 /dev/video0").
  virtual std::string describe() const = 0;
};

}  // namespace probeless
