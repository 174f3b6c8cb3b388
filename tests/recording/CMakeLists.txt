probeless_test(recording_tests
  SOURCES time_test.cpp response_test.cpp reader_test.cpp writer_test.cpp
  DEPENDS probeless_recording)
