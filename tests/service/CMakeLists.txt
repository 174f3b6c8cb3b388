probeless_test(service_tests
  SOURCES config_test.cpp journal_log_test.cpp service_test.cpp recording_source_test.cpp passthrough_test.cpp systemd_notify_test.cpp
          daemon_test.cpp
  DEPENDS probeless_service)
# The daemon tests start the real probelessd.
add_dependencies(service_tests probelessd)
