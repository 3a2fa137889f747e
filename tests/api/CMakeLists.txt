# Every *_test.cc here joins api_tests (pure codecs: no server, no PCL).
file(GLOB ENGRAM_API_TESTS CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
engram_test(api_tests SOURCES ${ENGRAM_API_TESTS} LIBS engram_api)
