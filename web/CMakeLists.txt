# The page, installed where [http] web_root points by default, with the one
# three.js file it imports (present after `npm ci` in web/).
install(FILES index.html app.js mixed-reality.js probeless-client.js DESTINATION ${CMAKE_INSTALL_DATADIR}/probeless/web)
install(FILES node_modules/three/build/three.module.js
        DESTINATION ${CMAKE_INSTALL_DATADIR}/probeless/web/node_modules/three/build OPTIONAL)

# The browser client's tests: the protocol module under node, and the page in
# headless Chromium against probelessd replaying recordings. They need node,
# `npm ci` in web/ (three, playwright-core from the npm registry) and
# /usr/bin/chromium (Debian's chromium package); without them they are not registered.
find_program(NODE_PROGRAM node)
if(NOT NODE_PROGRAM)
  message(STATUS "web tests: node not found, not registered")
  return()
endif()
add_test(NAME web_client COMMAND ${NODE_PROGRAM} --test test/client.test.js
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/playwright-core AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/three
   AND EXISTS /usr/bin/chromium AND TARGET probelessd)
  add_test(NAME web_browser COMMAND ${NODE_PROGRAM} --test test/browser.test.js
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(web_browser PROPERTIES
    ENVIRONMENT "PROBELESSD=$<TARGET_FILE:probelessd>;PROBELESS_DATA=${PROJECT_SOURCE_DIR}/../shared/data"
    TIMEOUT 900)
else()
  message(STATUS "web tests: web/node_modules (npm ci in web/) or /usr/bin/chromium missing, web_browser not registered")
endif()
