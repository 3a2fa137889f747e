engram_test(common_tests
  SOURCES status_test.cc flags_test.cc random_test.cc
  LIBS engram_common)
