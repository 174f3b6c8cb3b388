# The probeless tool's commands, run as a user would.
probeless_test(cli_tests SOURCES record_command_test.cpp DEPENDS probeless_recording)
add_dependencies(cli_tests probeless)
