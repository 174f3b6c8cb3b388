# The installed layout, from GNUInstallDirs: with CMAKE_INSTALL_PREFIX=/usr (the
# .deb) the config goes to /etc/probeless and the unit to /usr/lib/systemd/system;
# with the default /usr/local, to /usr/local/etc/probeless and
# /usr/local/lib/systemd/system (both on systemd's unit search path). The unit
# is generated with these paths, so it always names the installed files.
set(PROBELESS_DOCDIR ${CMAKE_INSTALL_FULL_DOCDIR})
configure_file(${PROJECT_SOURCE_DIR}/systemd/probelessd.service.in
               ${PROJECT_BINARY_DIR}/systemd/probelessd.service @ONLY)
configure_file(${PROJECT_SOURCE_DIR}/systemd/probelessd.socket.in
               ${PROJECT_BINARY_DIR}/systemd/probelessd.socket @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/systemd/probelessd.service ${PROJECT_BINARY_DIR}/systemd/probelessd.socket
        DESTINATION lib/systemd/system)
install(FILES ${PROJECT_SOURCE_DIR}/systemd/probeless-sysusers.conf DESTINATION lib/sysusers.d
        RENAME probeless.conf)
install(FILES ${PROJECT_SOURCE_DIR}/systemd/probeless-tmpfiles.conf DESTINATION lib/tmpfiles.d
        RENAME probeless.conf)
install(FILES ${PROJECT_SOURCE_DIR}/config/probeless.toml DESTINATION ${CMAKE_INSTALL_FULL_SYSCONFDIR}/probeless)
file(GLOB probeless_docs ${PROJECT_SOURCE_DIR}/docs/*.md)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${probeless_docs} DESTINATION ${CMAKE_INSTALL_DOCDIR})

# Man pages from the programs' own --help and --version (help2man), so they
# cannot drift from the options.
find_program(HELP2MAN_PROGRAM help2man)
if(HELP2MAN_PROGRAM)
  set(man_pages)
  foreach(page "probelessd;8;serve live outdoor illumination estimates over a socket"
               "probeless;1;outdoor illumination tools: replay, eval, synth, sun, bench, clients")
    list(GET page 0 program)
    list(GET page 1 section)
    list(GET page 2 summary)
    set(out ${PROJECT_BINARY_DIR}/man/${program}.${section})
    add_custom_command(OUTPUT ${out}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/man
      COMMAND ${HELP2MAN_PROGRAM} --no-info --no-discard-stderr --section ${section} --name ${summary}
              --output ${out} $<TARGET_FILE:${program}>
      DEPENDS ${program}
      COMMENT "man page ${program}(${section})")
    install(FILES ${out} DESTINATION ${CMAKE_INSTALL_MANDIR}/man${section})
    list(APPEND man_pages ${out})
  endforeach()
  add_custom_target(man_pages ALL DEPENDS ${man_pages})
else()
  message(STATUS "help2man not found: no man pages (apt-get install help2man)")
endif()
