# probelessd: config, threads, signals, systemd integration.
probeless_stage(service
  SOURCES service.cpp service_config.cpp journal_log.cpp systemd_notify.cpp passthrough.cpp recording_source.cpp
          processor_pipeline.cpp startup.cpp fd_limit.cpp socket_activation.cpp daemon.cpp
  DEPENDS probeless_publish probeless_client probeless_drivers probeless_pipeline PkgConfig::TOMLPP PkgConfig::SYSTEMD
          spdlog::spdlog CLI11::CLI11 Threads::Threads)
target_compile_definitions(probeless_service PRIVATE PROBELESS_VERSION="${PROJECT_VERSION}")
# Only service_config.cpp sees the install prefix (default_web_root()): the
# package's reconfigure with another prefix recompiles that one file.
set_source_files_properties(service_config.cpp PROPERTIES
  COMPILE_DEFINITIONS PROBELESS_DEFAULT_WEB_ROOT="${CMAKE_INSTALL_FULL_DATADIR}/probeless/web")

add_executable(probelessd probelessd_main.cpp)
target_link_libraries(probelessd PRIVATE probeless_service)
target_include_directories(probelessd PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
install(TARGETS probelessd RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
