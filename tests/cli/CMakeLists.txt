# The probeless command-line tool, run as a child process, as a user would.
probeless_test(cli_tests SOURCES replay_command_test.cpp record_command_test.cpp main_test.cpp
               DEPENDS probeless_recording)
add_dependencies(cli_tests probeless)
target_compile_definitions(cli_tests PRIVATE PROBELESS_TEST_VERSION="${PROJECT_VERSION}")

# The options shared by the pipeline commands, compiled in: they are no library of their own.
probeless_test(cli_options_tests SOURCES pipeline_options_test.cpp ${PROJECT_SOURCE_DIR}/src/cli/pipeline_options.cpp
               DEPENDS probeless_core CLI11::CLI11)
