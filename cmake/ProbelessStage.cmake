# probeless_stage(NAME SOURCES ... DEPENDS ...)
# Declares the library of one pipeline stage: probeless_<NAME>, with the public
# headers in include/ and the stage's own directory as private include path.
function(probeless_stage NAME)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPENDS" ${ARGN})
  add_library(probeless_${NAME} STATIC ${ARG_SOURCES})
  target_include_directories(probeless_${NAME}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(probeless_${NAME} PUBLIC ${ARG_DEPENDS})
  set_target_properties(probeless_${NAME} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# probeless_test(NAME SOURCES ... DEPENDS ...)
# One GoogleTest executable per stage, registered with CTest. Tests run with the
# repository root as working directory, so ../shared/data is found beside it.
function(probeless_test NAME)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPENDS" ${ARGN})
  add_executable(${NAME} ${ARG_SOURCES})
  # One file per translation unit even in a unity build (CMAKE_UNITY_BUILD, the
  # CI's sanitizer stage): each test file keeps its helpers in an anonymous
  # namespace under short names (prepared, error_of, FrameFixture) that its
  # neighbours reuse with other meanings.
  set_target_properties(${NAME} PROPERTIES UNITY_BUILD OFF)
  target_link_libraries(${NAME} PRIVATE ${ARG_DEPENDS} probeless_build_paths GTest::gtest GTest::gtest_main
                                        GTest::gmock)
  target_include_directories(${NAME} PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/src)
  include(GoogleTest)
  gtest_discover_tests(${NAME} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "PROBELESS_BINARY_DIR=${PROJECT_BINARY_DIR}")
endfunction()

# probeless_build_paths: source_dir() and binary_dir() for the tests and the
# benchmarks (tests/build_paths.hpp). One generated file holds the absolute
# paths, so no other object's compile flags name the tree (a compiler cache
# then shares the tests' objects between checkouts).
function(probeless_build_paths_library)
  configure_file(${PROJECT_SOURCE_DIR}/cmake/build_paths.cpp.in ${PROJECT_BINARY_DIR}/build_paths.cpp @ONLY)
  add_library(probeless_build_paths STATIC ${PROJECT_BINARY_DIR}/build_paths.cpp)
  target_include_directories(probeless_build_paths PUBLIC ${PROJECT_SOURCE_DIR}/tests)
endfunction()
