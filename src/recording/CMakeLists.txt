probeless_stage(recording
  SOURCES time.cpp response.cpp json_util.cpp json_parse.cpp rig_json.cpp frame_entry.cpp frame_image.cpp reader.cpp
          writer.cpp png_file.cpp png_encode.cpp png_codec.cpp jpeg_codec.cpp task_pool.cpp source_state.cpp config_table.cpp
  DEPENDS ${OpenCV_LIBS} PNG::PNG JPEG::JPEG nlohmann_json::nlohmann_json PkgConfig::TOMLPP)
