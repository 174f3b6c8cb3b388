# The `probeless` command-line tool. Every subcommand lives in its own
# *_command.cpp and registers itself (see commands.hpp), so adding one is adding a file.
file(GLOB command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_command.cpp)
add_executable(probeless main.cpp commands.cpp progress.cpp pipeline_options.cpp debug_output.cpp ${command_sources})
target_include_directories(probeless PRIVATE ${PROJECT_SOURCE_DIR}/src)
# Each command file registers itself through its own `reg` object: one file
# per translation unit even in a unity build.
set_target_properties(probeless PROPERTIES UNITY_BUILD OFF)
target_link_libraries(probeless PRIVATE probeless_core CLI11::CLI11 spdlog::spdlog)
target_compile_definitions(probeless PRIVATE PROBELESS_VERSION="${PROJECT_VERSION}")
install(TARGETS probeless RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
