# Publishing: the protocol's JSON objects and the socket server (standalone Asio),
# and the optional HTTP + WebSocket endpoint. It needs the pipeline's
# FrameReport type (a header), the estimate stage's names of the light models
# and the render stage's scene model.
#
# websocketpp 0.8 does not compile as C++20, so its one translation unit is a
# C++17 library whose header uses only standard types.
add_library(probeless_http_endpoint STATIC http_endpoint.cpp)
set_target_properties(probeless_http_endpoint PROPERTIES CXX_STANDARD 17 POSITION_INDEPENDENT_CODE ON)
target_compile_definitions(probeless_http_endpoint PUBLIC ASIO_STANDALONE)
target_link_libraries(probeless_http_endpoint PUBLIC Threads::Threads)

probeless_stage(publish
  SOURCES sh_frames.cpp messages.cpp smoothing.cpp request.cpp server.cpp scene_json.cpp http_server.cpp
  DEPENDS probeless_recording probeless_estimate probeless_render probeless_http_endpoint ${OpenCV_LIBS}
          nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(probeless_publish PUBLIC ASIO_STANDALONE PRIVATE PROBELESS_VERSION="${PROJECT_VERSION}")
