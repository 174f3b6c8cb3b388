# The client library of the protocol (include/probeless/client.hpp): what a
# renderer or tool links to talk to probelessd. Only Asio (header-only,
# private) and nlohmann-json; installed with a CMake package and pkg-config file.
add_library(probeless_client STATIC endpoint.cpp line_client.cpp illum_reading.cpp client.cpp client_session.cpp)
add_library(probeless::client ALIAS probeless_client)
target_include_directories(probeless_client PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_definitions(probeless_client PRIVATE ASIO_STANDALONE)
# nlohmann-json is header-only and private: installed consumers need only Threads.
target_link_libraries(probeless_client PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> PUBLIC Threads::Threads)
set_target_properties(probeless_client PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME client
                                                  OUTPUT_NAME probeless-client)

include(CMakePackageConfigHelpers)
set(probeless_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/probeless)
install(TARGETS probeless_client EXPORT probelessTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${PROJECT_SOURCE_DIR}/include/probeless/client.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/probeless)
install(EXPORT probelessTargets NAMESPACE probeless:: DESTINATION ${probeless_cmake_dir})
configure_package_config_file(probelessConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/probelessConfig.cmake
                              INSTALL_DESTINATION ${probeless_cmake_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/probelessConfigVersion.cmake
                                 COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/probelessConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/probelessConfigVersion.cmake DESTINATION ${probeless_cmake_dir})
configure_file(probeless-client.pc.in ${CMAKE_CURRENT_BINARY_DIR}/probeless-client.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/probeless-client.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
