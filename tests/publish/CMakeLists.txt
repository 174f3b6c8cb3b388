probeless_test(publish_tests
  SOURCES sh_frames_test.cpp messages_test.cpp smoothing_test.cpp request_test.cpp bounded_queue_test.cpp server_test.cpp
          http_server_test.cpp
  DEPENDS probeless_publish probeless_client)
