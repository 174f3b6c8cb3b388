probeless_stage(recording
  SOURCES time.cpp response.cpp json_util.cpp json_parse.cpp rig_json.cpp frame_entry.cpp frame_image.cpp reader.cpp
          writer.cpp png_file.cpp task_pool.cpp source_state.cpp config_table.cpp
  DEPENDS ${OpenCV_LIBS} PNG::PNG nlohmann_json::nlohmann_json PkgConfig::TOMLPP)
