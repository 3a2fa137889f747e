include(GoogleTest)

# One test binary per folder of the tree.
function(engram_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  engram_target_options(${name})
  target_compile_definitions(${name} PRIVATE
      ENGRAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      ENGRAM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock
                        GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "ENGRAM_TEST=1")
endfunction()

engram_test(common_tests
  SOURCES common/status_test.cc common/flags_test.cc common/random_test.cc
  LIBS engram_common)

engram_test(perception_tests
  SOURCES perception/good_test.cc perception/table_good_test.cc
          perception/degenerate_test.cc perception/cloud_io_test.cc
          perception/real_views_test.cc perception/baselines_test.cc
  LIBS engram_perception engram_synthetic)

engram_test(tools_tests
  SOURCES tools/describe_cli_test.cc
  LIBS engram_perception engram_synthetic nlohmann_json::nlohmann_json)
add_dependencies(tools_tests engram)
