# One folder per back end (and for the shared base and registry).
probeless_test(drivers_tests
  SOURCES replay/replay_source_test.cpp replay/pacing_clock_test.cpp base/device_source_test.cpp
          base/device_clock_test.cpp base/rig_file_test.cpp registry/source_registry_test.cpp encoder/quadrature_decoder_test.cpp
          v4l2/v4l2_source_test.cpp base/angle_history_test.cpp base/frame_pairer_test.cpp encoder/encoder_settings_test.cpp
          encoder/usb_counter_report_test.cpp encoder/usb_encoder_test.cpp encoder/encoder_listing_test.cpp
  DEPENDS probeless_drivers probeless_sun)
target_include_directories(drivers_tests PRIVATE ${PROJECT_SOURCE_DIR}/drivers)

# Aravis: the pure parts, and end to end against Aravis' fake cameras.
if(TARGET PkgConfig::ARAVIS)
  probeless_test(aravis_tests
    SOURCES aravis/pixel_format_test.cpp aravis/aravis_source_test.cpp
            aravis/aravis_gv_test.cpp aravis/aravis_settings_test.cpp
    DEPENDS probeless_drivers)
  target_include_directories(aravis_tests PRIVATE ${PROJECT_SOURCE_DIR}/drivers)
endif()

# Encoders on GPIO lines: the angle source through a scripted edge reader, and libgpiod's errors.
if(TARGET PkgConfig::GPIOD)
  target_compile_definitions(drivers_tests PRIVATE PROBELESS_WITH_GPIOD)
  probeless_test(encoder_tests SOURCES encoder/encoder_angles_test.cpp DEPENDS probeless_drivers)
  target_include_directories(encoder_tests PRIVATE ${PROJECT_SOURCE_DIR}/drivers)
endif()

# USB counter devices: the real libusb on this machine (no such device here).
if(TARGET PkgConfig::LIBUSB)
  probeless_test(usb_tests SOURCES encoder/libusb_transport_test.cpp DEPENDS probeless_drivers)
  target_include_directories(usb_tests PRIVATE ${PROJECT_SOURCE_DIR}/drivers)
endif()
