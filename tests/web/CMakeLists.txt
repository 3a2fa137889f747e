# The web console's end-to-end browser test (tests/web/console.test.mjs):
# node drives Debian's chromium through playwright-core against the real
# engramd. Registered whenever the console is built (npm found); it fails
# with a message when chromium or the npm packages are missing.
if(NOT TARGET engram_web)
  message(STATUS "engram: no web console target, web_console_test skipped")
  return()
endif()
add_test(NAME web_console_test
         COMMAND ${ENGRAM_NODE} --test --test-reporter=spec
                 ${CMAKE_CURRENT_SOURCE_DIR}/console.test.mjs)
set_tests_properties(web_console_test PROPERTIES
  ENVIRONMENT "ENGRAM_BINARY_DIR=${CMAKE_BINARY_DIR};ENGRAM_SOURCE_DIR=${CMAKE_SOURCE_DIR};ENGRAM_TEST=1"
  LABELS web_console_test
  TIMEOUT 120)
