# Publishing: the protocol's JSON objects and the socket server (standalone Asio).
# It needs the pipeline's FrameReport type (a header) and the estimate stage's
# names of the light models.
probeless_stage(publish
  SOURCES sh_frames.cpp messages.cpp request.cpp server.cpp
  DEPENDS probeless_recording probeless_estimate ${OpenCV_LIBS} nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(probeless_publish PUBLIC ASIO_STANDALONE PRIVATE PROBELESS_VERSION="${PROJECT_VERSION}")
