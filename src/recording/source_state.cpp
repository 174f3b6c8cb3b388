#include "probeless/frame_source.hpp"

namespace probeless {

const char* to_string(SourceState state) {
  switch (state) {
    case SourceState::Streaming:
      return "streaming";
    case SourceState::Replay:
      return "replay";
    case SourceState::Finished:
      return "finished";
    case SourceState::Disconnected:
      return "disconnected";
    case SourceState::Reconnecting:
      return "reconnecting";
  }
  return "unknown";
}

}  // namespace probeless
