engram_test(tools_tests
  SOURCES describe_cli_test.cc
  LIBS engram_perception engram_synthetic nlohmann_json::nlohmann_json)
add_dependencies(tools_tests engram)
