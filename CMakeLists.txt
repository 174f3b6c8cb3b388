cmake_minimum_required(VERSION 3.25)
project(probeless VERSION 0.1.0 LANGUAGES CXX)

# probeless: outdoor illumination estimation from a stereo camera.
# One library per pipeline stage (src/<stage>), linked in pipeline order:
#   recording -> geometry -> sun -> shadow -> estimate -> pipeline -> render -> publish -> service
# plus client (the protocol's client library, which depends on no stage)
# plus synth (synthetic recordings) and eval (scoring against truth).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(PROBELESS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PROBELESS_BUILD_TESTS "Build the tests" ON)
option(PROBELESS_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)
option(PROBELESS_BUILD_FUZZ "Build the libFuzzer targets of the parsers (clang only; see docs/fuzzing.md)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
# Line tables only (-g1, after CMake's -g) in RelWithDebInfo: backtraces and
# profiles keep file:line, and the template-heavy build (OpenCV, Eigen, Asio)
# compiles ~20 % faster, which the 2-core CI needs.
add_compile_options($<$<CONFIG:RelWithDebInfo>:-g1>)
if(PROBELESS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(PROBELESS_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PROBELESS_BUILD_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
  endif()
  # Every library the fuzz targets link is built with coverage for libFuzzer and
  # AddressSanitizer; the targets themselves add -fsanitize=fuzzer (fuzz/).
  add_compile_options(-fsanitize=fuzzer-no-link,address -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake /usr/share/cmake/geographiclib)
include(GNUInstallDirs)
include(ProbelessDependencies)
include(ProbelessStage)

enable_testing()

# Stages in pipeline order; a stage links only the stages before it.
foreach(dir src/recording src/geometry src/sun src/shadow src/estimate src/pipeline src/render
            src/publish src/client drivers src/synth src/eval src/service src/cli)
  add_subdirectory(${dir})
endforeach()

# probeless_core: the whole pipeline as one library, for the daemon, the CLI and the tests.
add_library(probeless_core INTERFACE)
foreach(stage recording geometry sun shadow estimate pipeline render publish client drivers synth eval service)
  target_link_libraries(probeless_core INTERFACE probeless_${stage})
endforeach()

if(PROBELESS_BUILD_TESTS OR PROBELESS_BUILD_BENCH)
  probeless_build_paths_library()
endif()
if(PROBELESS_BUILD_TESTS)
  add_subdirectory(tests)
  add_subdirectory(web)
endif()
if(PROBELESS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(PROBELESS_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

include(ProbelessInstall)
include(ProbelessPackaging)
