# Every *_test.cc here joins grasp_bench_tests; the HTTP test runs the real
# engramd (built first).
file(GLOB ENGRAM_GRASP_BENCH_TESTS CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
engram_test(grasp_bench_tests
  SOURCES ${ENGRAM_GRASP_BENCH_TESTS}
  LIBS engram_grasp_bench engram_synthetic)
add_dependencies(grasp_bench_tests engramd)
