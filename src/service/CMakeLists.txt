# probelessd: config, threads, signals, systemd integration.
set(service_sources service.cpp service_config.cpp journal_log.cpp systemd_notify.cpp
    passthrough.cpp daemon.cpp recording_source.cpp)
set(service_deps probeless_publish probeless_drivers PkgConfig::TOMLPP PkgConfig::SYSTEMD spdlog::spdlog
    CLI11::CLI11 Threads::Threads)
# The estimator when the pipeline is part of the build; a pass-through otherwise.
if(TARGET probeless_pipeline)
  list(APPEND service_sources processor_pipeline.cpp)
  list(APPEND service_deps probeless_pipeline)
else()
  list(APPEND service_sources processor_stub.cpp)
endif()
probeless_stage(service SOURCES ${service_sources} DEPENDS ${service_deps})
target_compile_definitions(probeless_service PRIVATE PROBELESS_VERSION="${PROJECT_VERSION}")

add_executable(probelessd probelessd_main.cpp)
target_link_libraries(probelessd PRIVATE probeless_service)
target_include_directories(probelessd PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
install(TARGETS probelessd RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/systemd/probelessd.service DESTINATION lib/systemd/system OPTIONAL)
install(FILES ${PROJECT_SOURCE_DIR}/systemd/probeless-sysusers.conf DESTINATION lib/sysusers.d
        RENAME probeless.conf OPTIONAL)
