# Every *_test.cc here joins models_tests; the CLI test runs the built binary.
file(GLOB ENGRAM_MODELS_TESTS CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
list(FILTER ENGRAM_MODELS_TESTS EXCLUDE REGEX ".*_cli_test\\.cc$")
engram_test(models_tests
  SOURCES ${ENGRAM_MODELS_TESTS}
  LIBS engram_models engram_perception engram_synthetic)
file(GLOB ENGRAM_MODELS_CLI_TESTS CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*_cli_test.cc)
if(ENGRAM_MODELS_CLI_TESTS)
  engram_test(models_cli_tests
    SOURCES ${ENGRAM_MODELS_CLI_TESTS}
    LIBS engram_perception engram_synthetic nlohmann_json::nlohmann_json)
  add_dependencies(models_cli_tests engram)
endif()
