probeless_test(service_tests
  SOURCES config_test.cpp journal_log_test.cpp service_test.cpp recording_source_test.cpp passthrough_test.cpp
          systemd_notify_test.cpp daemon_test.cpp startup_test.cpp fd_limit_test.cpp
          socket_activation_test.cpp
  DEPENDS probeless_service)
# The daemon tests start the real probelessd.
add_dependencies(service_tests probelessd)
target_compile_definitions(service_tests PRIVATE PROBELESS_TEST_VERSION="${PROJECT_VERSION}")
# The unit generated with the install paths is hardened to exposure <= 2.0.
add_test(NAME SystemdUnit.ExposureAtMostTwo
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/service/unit_exposure.sh
                 ${PROJECT_BINARY_DIR}/systemd/probelessd.service 2.0)
# Both units (the service and the optional socket) pass systemd-analyze verify.
add_test(NAME SystemdUnit.SocketUnitVerifies
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/service/unit_verify.sh
                 ${PROJECT_BINARY_DIR}/systemd/probelessd.socket ${PROJECT_BINARY_DIR}/systemd/probelessd.service
                 $<TARGET_FILE:probelessd>)
