# Eigen and nlohmann-json only for the include paths of the precompiled
# header every test binary shares; common/ itself uses neither.
engram_test(common_tests
  SOURCES status_test.cc flags_test.cc random_test.cc layering_test.cc
          ../testing/layering.cc
  LIBS engram_common Eigen3::Eigen nlohmann_json::nlohmann_json)
