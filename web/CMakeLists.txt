# The web console (docs/web.md): a Vite + three.js app built with npm into
# ${CMAKE_BINARY_DIR}/web/dist, which engramd serves at / (its --web-root
# default). Part of ALL, so scripts/build.sh builds it. Without npm the
# console is skipped with a message; engramd then answers / with a page
# saying how to build it.
find_program(ENGRAM_NPM npm)
find_program(ENGRAM_NODE node)
if(NOT ENGRAM_NPM OR NOT ENGRAM_NODE)
  message(STATUS "engram: node/npm not found, the web console is not built "
                 "(scripts/install_deps.sh installs them)")
  return()
endif()

set(ENGRAM_WEB_DIST ${CMAKE_BINARY_DIR}/web/dist CACHE INTERNAL "")
set(web_src ${CMAKE_CURRENT_SOURCE_DIR})
# npm ci only when the lock file changed. node_modules is in the source tree
# and shared by every build directory: npm runs under a lock, and not at all
# when node_modules already holds this lock file (npm_ci.cmake).
set(npm_stamp ${CMAKE_CURRENT_BINARY_DIR}/npm-ci.stamp)
add_custom_command(
  OUTPUT ${npm_stamp}
  COMMAND flock ${web_src}/node_modules.lock
          ${CMAKE_COMMAND} -DNPM=${ENGRAM_NPM} -DWEB=${web_src}
          -P ${web_src}/npm_ci.cmake
  COMMAND ${CMAKE_COMMAND} -E touch ${npm_stamp}
  DEPENDS ${web_src}/package-lock.json ${web_src}/package.json
          ${web_src}/npm_ci.cmake
  WORKING_DIRECTORY ${web_src}
  COMMENT "web console: npm ci"
  VERBATIM)

file(GLOB web_sources CONFIGURE_DEPENDS ${web_src}/src/*)
add_custom_command(
  OUTPUT ${ENGRAM_WEB_DIST}/index.html
  COMMAND flock ${web_src}/node_modules.lock
          ${CMAKE_COMMAND} -E env ENGRAM_WEB_OUT=${ENGRAM_WEB_DIST}
          ${ENGRAM_NPM} run --silent build -- --logLevel warn
  DEPENDS ${npm_stamp} ${web_sources} ${web_src}/index.html
          ${web_src}/vite.config.js
  WORKING_DIRECTORY ${web_src}
  COMMENT "web console: vite build into ${ENGRAM_WEB_DIST}"
  VERBATIM)
add_custom_target(engram_web ALL DEPENDS ${ENGRAM_WEB_DIST}/index.html)
