engram_test(common_tests
  SOURCES status_test.cc flags_test.cc random_test.cc hash_test.cc
          writer_preferring_shared_mutex_test.cc
          layering_test.cc
          ../testing/layering.cc
  LIBS engram_common)
