probeless_test(recording_tests
  SOURCES time_test.cpp response_test.cpp json_util_test.cpp json_parse_test.cpp rig_json_test.cpp
          frame_entry_test.cpp frame_image_test.cpp reader_test.cpp writer_test.cpp png_file_test.cpp png_encode_test.cpp png_codec_test.cpp jpeg_codec_test.cpp task_pool_test.cpp
  DEPENDS probeless_recording)
