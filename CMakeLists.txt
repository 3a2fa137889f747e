cmake_minimum_required(VERSION 3.25)
project(engram VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ENGRAM_BUILD_TESTS "Build the tests" ON)
option(ENGRAM_BUILD_BENCH "Build engram_bench" ON)
# Warnings are errors in the tested build (scripts/test.sh); a user's build
# (scripts/run.sh) with another compiler version only reports them.
option(ENGRAM_WERROR "Treat warnings in engram's own code as errors" ON)
set(ENGRAM_SANITIZE "" CACHE STRING
    "Sanitizers for every target, for example address,undefined")

find_program(ENGRAM_CCACHE ccache)
if(ENGRAM_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${ENGRAM_CCACHE}")
endif()

if(ENGRAM_SANITIZE)
  add_compile_options(-fsanitize=${ENGRAM_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  # Under ASan Eigen stops trusting malloc's 16-byte alignment and frees with
  # its hand-made scheme, but Debian's PCL (not instrumented) allocates with
  # plain malloc: memory crossing the boundary (pcl::PointCloud) would be
  # freed wrongly. Keep Eigen's choice the same as PCL's.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_link_options(-fsanitize=${ENGRAM_SANITIZE})
endif()

# Debian 12: PCL's config drags in VTK, whose MPI target is broken; engram
# uses no PCL visualisation, so VTK is never looked for.
set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
find_package(PCL 1.13 REQUIRED COMPONENTS common io features kdtree search octree segmentation)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(Threads REQUIRED)

# PCL as one imported target whose headers are system headers, so our
# warnings-as-errors do not fire inside PCL.
add_library(engram_pcl INTERFACE)
target_include_directories(engram_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
target_link_libraries(engram_pcl INTERFACE ${PCL_LIBRARIES})

# The sanitizer build (scripts/test.sh, docs/testing.md "Build time"): line
# tables are all ASan and UBSan need for reports with file:line, and full
# debug information of the Eigen and PCL templates was most of the compile
# time. GCC (what scripts/test.sh uses) is cheapest at -O1; clang compiles
# -O2 with sanitizers as fast as -O1.
# project() has already made the cache entry, empty: it is filled here
# unless the user gave flags.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set(ENGRAM_SANITIZE_FLAGS "-O2 -gline-tables-only -DNDEBUG")
else()
  set(ENGRAM_SANITIZE_FLAGS "-O1 -g1 -DNDEBUG")
endif()
if(NOT CMAKE_CXX_FLAGS_SANITIZE)
  set(CMAKE_CXX_FLAGS_SANITIZE "${ENGRAM_SANITIZE_FLAGS}" CACHE STRING
      "Flags of the Sanitize build type" FORCE)
endif()
set(CMAKE_EXE_LINKER_FLAGS_SANITIZE "" CACHE STRING "")
set(CMAKE_SHARED_LINKER_FLAGS_SANITIZE "" CACHE STRING "")

# Precompiled headers: most of a translation unit's compile time is parsing
# and instantiating the same standard, Eigen, nlohmann-json and GoogleTest
# headers (docs/testing.md, "Build time"). Each target precompiles the sets
# its own layer may use, so a PCH never makes a header of a higher layer
# visible (api/ sees no Eigen). -DENGRAM_PCH=OFF builds without them.
option(ENGRAM_PCH "Precompile the common third-party headers" ON)
set(ENGRAM_PCH_std <algorithm> <array> <cmath> <cstdint> <cstring>
    <functional> <map> <memory> <mutex> <optional> <sstream> <string>
    <string_view> <unordered_map> <utility> <vector>)
set(ENGRAM_PCH_json <nlohmann/json.hpp>)
set(ENGRAM_PCH_eigen <Eigen/Core> <Eigen/Geometry> <Eigen/Eigenvalues>)
set(ENGRAM_PCH_gtest <gtest/gtest.h> <gmock/gmock.h>)

# Warnings as errors on our own code only. PCH names the header sets
# (std, json, eigen, gtest) the target precompiles; without it: std, eigen
# and json, what the layers above api/ use.
function(engram_target_options target)
  cmake_parse_arguments(O "" "" "PCH" ${ARGN})
  if(NOT O_PCH)
    set(O_PCH std eigen json)
  endif()
  if(ENGRAM_PCH AND NOT O_PCH STREQUAL "none")
    set(headers)
    foreach(set ${O_PCH})
      list(APPEND headers ${ENGRAM_PCH_${set}})
    endforeach()
    target_precompile_headers(${target} PRIVATE ${headers})
  endif()
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
                                           -Wconversion)
  if(ENGRAM_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    # The same warnings under both compilers: clang's -Wconversion also
    # warns on signedness, which GCC's leaves to -Wsign-conversion.
    target_compile_options(${target} PRIVATE -Wno-sign-conversion)
  endif()
  if(ENGRAM_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # With sanitizers GCC 12 reports maybe-uninitialized inside PCL's
    # templates (spin_image.hpp) at our instantiation points: false
    # positives from the instrumentation, not our code.
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
endfunction()

# The libFuzzer tree (docs/testing.md "Fuzzing", scripts/fuzz.sh): only the
# fuzz targets and the part of each layer they reach, every file of ours
# instrumented for coverage, ASan and UBSan. Debian's PCL is not.
option(ENGRAM_FUZZ "Build only the libFuzzer targets of fuzz/ (clang)" OFF)
if(ENGRAM_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()

# The layers, bottom up (docs/design.md section 11); a folder joins the
# build when it has a CMakeLists.txt.
foreach(layer common perception models storage migrations api server clients
        tools)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${layer}/CMakeLists.txt)
    add_subdirectory(${layer})
  endif()
endforeach()

# The web console (docs/web.md; skipped with a message when npm is missing).
add_subdirectory(web)

if(ENGRAM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(ENGRAM_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
