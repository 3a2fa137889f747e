include(GoogleTest)

# Where the tests find the source and build trees (tests/testing/paths.h): in
# one library, so no test object's compile line names the checkout's folder
# and a clone elsewhere reuses the compiler cache.
add_library(engram_test_paths STATIC testing/paths.cc)
engram_target_options(engram_test_paths PCH none)
target_compile_definitions(engram_test_paths PRIVATE
    ENGRAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ENGRAM_BINARY_DIR="${PROJECT_BINARY_DIR}")

# A private PostgreSQL server for the tests of the PostgreSQL store
# (tests/testing/postgres_cluster.h), with libpq to set databases up.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ENGRAM_TEST_LIBPQ REQUIRED IMPORTED_TARGET libpq)
add_library(engram_test_postgres STATIC testing/postgres_cluster.cc)
engram_target_options(engram_test_postgres PCH none)
target_link_libraries(engram_test_postgres PUBLIC engram_common
                      engram_test_paths PkgConfig::ENGRAM_TEST_LIBPQ
                      GTest::gtest)

# One test binary per folder of the tree: tests/<folder>/CMakeLists.txt calls
# engram_test().
function(engram_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  engram_target_options(${name} PCH std eigen json gtest)
  if(ENGRAM_SANITIZE)
    # A test file's own code is thin (what it tests is in the libraries, at
    # the build's optimisation): unoptimised, it compiles in half the time
    # and the sanitizers check it the same.
    target_compile_options(${name} PRIVATE -O0)
  endif()
  # Eigen and nlohmann-json for the precompiled header every suite shares.
  target_link_libraries(${name} PRIVATE ${T_LIBS} engram_test_paths GTest::gtest GTest::gmock
                        GTest::gtest_main Eigen3::Eigen
                        nlohmann_json::nlohmann_json)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "ENGRAM_TEST=1" LABELS ${name})
endfunction()

# Every tests/<folder>/ with a CMakeLists.txt joins (sorted, so the order is
# stable).
file(GLOB ENGRAM_TEST_DIRS LIST_DIRECTORIES true RELATIVE
     ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT ENGRAM_TEST_DIRS)
foreach(dir ${ENGRAM_TEST_DIRS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
