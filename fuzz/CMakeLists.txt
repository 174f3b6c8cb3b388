# libFuzzer targets of the parsers that take outside input (docs/fuzzing.md).
# `cmake --build build-fuzz --target fuzzers` builds them and only the code they
# reach: the recording stage, and the sources of the request parser and of the
# config loaders (the stages around them need not be built).

add_custom_target(fuzzers)

# probeless_fuzzer(NAME SOURCES ... DEPENDS ...)
function(probeless_fuzzer NAME)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPENDS" ${ARGN})
  add_executable(${NAME} ${ARG_SOURCES})
  target_link_libraries(${NAME} PRIVATE ${ARG_DEPENDS})
  target_include_directories(${NAME} PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
  target_link_options(${NAME} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzzers ${NAME})
endfunction()

# The socket request parser (publish stage): request.cpp and the frame names it uses.
add_library(probeless_fuzz_request STATIC ${PROJECT_SOURCE_DIR}/src/publish/request.cpp
                                          ${PROJECT_SOURCE_DIR}/src/publish/sh_frames.cpp)
target_include_directories(probeless_fuzz_request PUBLIC ${PROJECT_SOURCE_DIR}/include
                           PRIVATE ${PROJECT_SOURCE_DIR}/src/publish)
target_link_libraries(probeless_fuzz_request PUBLIC nlohmann_json::nlohmann_json opencv_core)
target_compile_definitions(probeless_fuzz_request PUBLIC ASIO_STANDALONE)

# The config loaders: [service], [source] (with the back ends' own tables, read
# by the drivers' registry), [site], [log] and the [pipeline] tables. toml++ is
# compiled in (header-only mode) so that its parser is instrumented too, not
# only the code that reads the parsed tables.
add_library(probeless_fuzz_config STATIC
            ${PROJECT_SOURCE_DIR}/src/service/service_config.cpp ${PROJECT_SOURCE_DIR}/src/sun/site_parse.cpp
            ${PROJECT_SOURCE_DIR}/src/pipeline/pipeline_config.cpp ${PROJECT_SOURCE_DIR}/src/pipeline/toml_fields.cpp)
target_include_directories(probeless_fuzz_config PUBLIC ${PROJECT_SOURCE_DIR}/include
                           PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/src/service)
# toml++ is header-only in the fuzz build (cmake/ProbelessDependencies.cmake).
target_compile_definitions(probeless_fuzz_config PUBLIC ASIO_STANDALONE)
target_link_libraries(probeless_fuzz_config PUBLIC probeless_drivers probeless_client probeless_geographiclib
                      nlohmann_json::nlohmann_json spdlog::spdlog opencv_core)

probeless_fuzzer(fuzz_request SOURCES fuzz_request.cpp DEPENDS probeless_fuzz_request)
probeless_fuzzer(fuzz_config SOURCES fuzz_config.cpp DEPENDS probeless_fuzz_config)
probeless_fuzzer(fuzz_recording_json SOURCES fuzz_recording_json.cpp DEPENDS probeless_recording)
probeless_fuzzer(fuzz_frames_line SOURCES fuzz_frames_line.cpp DEPENDS probeless_recording)
probeless_fuzzer(fuzz_frame_image SOURCES fuzz_frame_image.cpp DEPENDS probeless_recording)
