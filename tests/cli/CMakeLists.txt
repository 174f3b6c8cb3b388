# The probeless command-line tool, run as a child process, as a user would.
probeless_test(cli_tests SOURCES replay_command_test.cpp record_command_test.cpp main_test.cpp
               DEPENDS probeless_recording)
add_dependencies(cli_tests probeless)
target_compile_definitions(cli_tests PRIVATE PROBELESS_TEST_VERSION="${PROJECT_VERSION}")
