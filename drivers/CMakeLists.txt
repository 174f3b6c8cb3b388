# Frame sources (frame_source.hpp): replay of recordings; live cameras later.
probeless_stage(drivers
  SOURCES replay/pacing_clock.cpp replay/replay_source.cpp
  DEPENDS probeless_recording Threads::Threads)
# Sources are named by their back end: #include "replay/replay_source.hpp".
target_include_directories(probeless_drivers PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
