probeless_test(sun_tests
  SOURCES solar_position_test.cpp delta_t_test.cpp
  DEPENDS probeless_sun)
