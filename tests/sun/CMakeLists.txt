probeless_test(sun_tests
  SOURCES solar_position_test.cpp delta_t_test.cpp site_parse_test.cpp north_reference_test.cpp pan_tilt_pose_test.cpp pose_calibration_test.cpp sun_cli_test.cpp
  DEPENDS probeless_sun nlohmann_json::nlohmann_json)
