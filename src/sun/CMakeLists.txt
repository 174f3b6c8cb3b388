probeless_stage(sun
  SOURCES delta_t.cpp solar_position.cpp site_parse.cpp north_reference.cpp pan_tilt_pose.cpp board_pose.cpp pan_tilt_calibration.cpp
  DEPENDS probeless_recording PkgConfig::ERFA probeless_geographiclib Ceres::ceres ${OpenCV_LIBS})
