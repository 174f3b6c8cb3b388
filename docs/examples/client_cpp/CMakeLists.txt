# A renderer-side program against the installed client library:
#   cmake -S docs/examples/client_cpp -B /tmp/client && cmake --build /tmp/client
cmake_minimum_required(VERSION 3.25)
project(probeless_client_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(probeless 0.1 REQUIRED)
add_executable(light_from_probeless light_from_probeless.cpp)
target_link_libraries(light_from_probeless PRIVATE probeless::client)
