probeless_stage(eval
  SOURCES truth.cpp
  DEPENDS probeless_recording nlohmann_json::nlohmann_json ${OpenCV_LIBS})
