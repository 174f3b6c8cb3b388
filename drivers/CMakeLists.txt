# Frame sources (frame_source.hpp, source_registry.hpp): the DeviceSource base,
# the registry, and one folder per back end.
probeless_stage(drivers
  SOURCES base/device_source.cpp base/device_clock.cpp registry/source_registry.cpp
          replay/pacing_clock.cpp replay/replay_source.cpp replay/replay_kind.cpp
  DEPENDS probeless_recording PkgConfig::TOMLPP Threads::Threads)
# Sources are named by their back end: #include "replay/replay_source.hpp".
target_include_directories(probeless_drivers PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
