# The Debian package (cpack -G DEB in a build configured with
# -DCMAKE_INSTALL_PREFIX=/usr): the binaries, the unit, the sysusers and
# tmpfiles files, the config (a conffile), docs, man pages and the client
# library with its CMake package and pkg-config file. docs/packaging.md.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME probeless)
set(CPACK_PACKAGE_VENDOR probeless)
set(CPACK_PACKAGE_CONTACT "probeless maintainers <maintainers@probeless.invalid>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "live outdoor illumination from a stereo camera, served over a socket")
set(CPACK_PACKAGE_DESCRIPTION
    "probelessd estimates the sun and sky light of an outdoor scene from a stereo camera, without a light probe, and publishes it as newline-delimited JSON to renderers.")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "adduser")
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_SET_DESTDIR ON)
configure_file(${PROJECT_SOURCE_DIR}/packaging/debian/conffiles.in ${PROJECT_BINARY_DIR}/debian/conffiles @ONLY)
foreach(script postinst prerm postrm)
  configure_file(${PROJECT_SOURCE_DIR}/packaging/debian/${script}.in ${PROJECT_BINARY_DIR}/debian/${script} @ONLY
                 FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ
                                  WORLD_EXECUTE)
endforeach()
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${PROJECT_BINARY_DIR}/debian/conffiles ${PROJECT_BINARY_DIR}/debian/postinst
                                       ${PROJECT_BINARY_DIR}/debian/prerm ${PROJECT_BINARY_DIR}/debian/postrm)
include(CPack)
