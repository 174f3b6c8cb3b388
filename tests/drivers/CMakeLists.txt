# One folder per back end (and for the shared base and registry).
probeless_test(drivers_tests
  SOURCES replay/replay_source_test.cpp replay/pacing_clock_test.cpp base/device_source_test.cpp
          base/device_clock_test.cpp registry/source_registry_test.cpp
  DEPENDS probeless_drivers)
target_include_directories(drivers_tests PRIVATE ${PROJECT_SOURCE_DIR}/drivers)
