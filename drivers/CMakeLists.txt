# Frame sources (frame_source.hpp, source_registry.hpp): the DeviceSource base,
# the registry, and one folder per back end.
probeless_stage(drivers
  SOURCES base/device_source.cpp base/device_clock.cpp base/rig_file.cpp base/angle_history.cpp registry/source_registry.cpp
          replay/pacing_clock.cpp replay/replay_source.cpp replay/replay_kind.cpp
          encoder/quadrature_decoder.cpp encoder/encoder_angles.cpp encoder/encoder_settings.cpp
          encoder/usb_counter_report.cpp encoder/usb_encoder.cpp encoder/encoder_listing.cpp
          v4l2/v4l2_io.cpp v4l2/v4l2_device.cpp v4l2/v4l2_source.cpp v4l2/v4l2_kind.cpp
  DEPENDS probeless_recording PkgConfig::TOMLPP Threads::Threads)
# Sources are named by their back end: #include "replay/replay_source.hpp".
target_include_directories(probeless_drivers PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)

# Aravis (GigE Vision / USB3 Vision cameras), when its development package is installed.
pkg_check_modules(ARAVIS IMPORTED_TARGET GLOBAL aravis-0.8)
if(ARAVIS_FOUND)
  target_sources(probeless_drivers PRIVATE aravis/pixel_format.cpp aravis/aravis_device.cpp
                 aravis/aravis_settings.cpp aravis/aravis_source.cpp aravis/aravis_kind.cpp)
  target_link_libraries(probeless_drivers PUBLIC PkgConfig::ARAVIS)
  target_compile_definitions(probeless_drivers PRIVATE PROBELESS_WITH_ARAVIS)
else()
  message(STATUS "aravis-0.8 not found: probelessd is built without the aravis source")
endif()

# GPIO quadrature encoders (libgpiod v1 API).
pkg_check_modules(GPIOD IMPORTED_TARGET GLOBAL libgpiod)
if(GPIOD_FOUND)
  target_sources(probeless_drivers PRIVATE encoder/gpiod_edge_reader.cpp)
  target_link_libraries(probeless_drivers PUBLIC PkgConfig::GPIOD)
  target_compile_definitions(probeless_drivers PRIVATE PROBELESS_WITH_GPIOD)
else()
  message(STATUS "libgpiod not found: built without GPIO encoders")
endif()

# USB counter devices for encoders (libusb-1.0): the transport; the protocol
# and the device's state machine are built regardless.
pkg_check_modules(LIBUSB IMPORTED_TARGET GLOBAL libusb-1.0)
if(LIBUSB_FOUND)
  target_sources(probeless_drivers PRIVATE encoder/libusb_transport.cpp)
  target_link_libraries(probeless_drivers PUBLIC PkgConfig::LIBUSB)
  target_compile_definitions(probeless_drivers PRIVATE PROBELESS_WITH_LIBUSB)
else()
  message(STATUS "libusb-1.0 not found: built without USB encoders")
endif()
