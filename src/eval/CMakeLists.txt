probeless_stage(eval
  SOURCES truth.cpp evaluate.cpp
  DEPENDS probeless_pipeline nlohmann_json::nlohmann_json ${OpenCV_LIBS})
