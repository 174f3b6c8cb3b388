# The client library against a real Server (tests/publish/server_fixture.hpp).
probeless_test(client_tests
  SOURCES line_client_test.cpp client_session_test.cpp illum_reading_test.cpp client_test.cpp
  DEPENDS probeless_client probeless_publish)
