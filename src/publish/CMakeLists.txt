# Publishing: the protocol's JSON objects and the socket server (standalone Asio).
# It needs only the pipeline's FrameReport type (a header), not its library.
probeless_stage(publish
  SOURCES sh_frames.cpp messages.cpp request.cpp server.cpp line_client.cpp client_session.cpp
  DEPENDS probeless_recording ${OpenCV_LIBS} nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(probeless_publish PUBLIC ASIO_STANDALONE PRIVATE PROBELESS_VERSION="${PROJECT_VERSION}")
