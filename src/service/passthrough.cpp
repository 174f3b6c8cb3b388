#include "processor.hpp"

namespace probeless::service {

FrameReport passthrough_report(const Frame& frame, const std::string& reason) {
  FrameReport r;
  r.illumination.frame_index = frame.index;
  r.illumination.t = frame.t;
  r.illumination.valid = false;
  r.illumination.reason = reason;
  r.illumination.stale = true;
  return r;
}

}  // namespace probeless::service
