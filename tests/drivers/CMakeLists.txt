probeless_test(drivers_tests
  SOURCES replay_source_test.cpp pacing_clock_test.cpp
  DEPENDS probeless_drivers)
