# Every *_test.cc here joins clients_tests: the C++ client and the curl
# walkthrough against a live engramd (built first; the walkthrough's scene
# steps run `engram datagen`).
file(GLOB ENGRAM_CLIENTS_TESTS CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
engram_test(clients_tests
  SOURCES ${ENGRAM_CLIENTS_TESTS} ../testing/scene_sequences.cc
  LIBS engram_client engram_synthetic engram_datagen)
add_dependencies(clients_tests engramd engram)
