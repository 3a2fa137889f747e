# Every *_test.cc here joins tools_tests; the CLI tests run the real
# `engram` binary, so it is built first.
file(GLOB ENGRAM_TOOLS_TESTS CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
engram_test(tools_tests
  SOURCES ${ENGRAM_TOOLS_TESTS} ../testing/scene_sequences.cc
  LIBS engram_perception engram_synthetic engram_datagen engram_eval
       engram_models engram_test_postgres nlohmann_json::nlohmann_json)
add_dependencies(tools_tests engram engramd)
