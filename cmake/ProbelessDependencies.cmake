# Every dependency comes from Debian 12's packages (see README.md and .ci/run).
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
# No imgcodecs: image files go through libpng and libjpeg directly
# (include/probeless/image_file.hpp), which keeps imgcodecs' own dependencies
# (GDAL, GDCM, OpenEXR, ...: some 60 MB of shared libraries) out of every
# process.
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d rgbd)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(Ceres REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GeographicLib REQUIRED)
pkg_check_modules(ERFA REQUIRED IMPORTED_TARGET erfa)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
if(PROBELESS_BUILD_FUZZ)
  # The fuzz build compiles toml++ in (its header-only mode) so that the config
  # parser is instrumented too: the pkg-config flags would select the
  # distribution's uninstrumented shared library (TOML_HEADER_ONLY=0).
  set_target_properties(PkgConfig::TOMLPP PROPERTIES INTERFACE_COMPILE_OPTIONS "" INTERFACE_LINK_LIBRARIES ""
                                                     INTERFACE_LINK_OPTIONS "")
  target_compile_definitions(PkgConfig::TOMLPP INTERFACE TOML_HEADER_ONLY=1)
endif()
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
pkg_check_modules(FLANN REQUIRED IMPORTED_TARGET flann)
if(PROBELESS_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(PROBELESS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

# GeographicLib's Debian find module sets GeographicLib_LIBRARIES / _INCLUDE_DIRS.
if(NOT TARGET probeless_geographiclib)
  add_library(probeless_geographiclib INTERFACE)
  target_include_directories(probeless_geographiclib INTERFACE ${GeographicLib_INCLUDE_DIRS})
  target_link_libraries(probeless_geographiclib INTERFACE ${GeographicLib_LIBRARIES})
endif()
