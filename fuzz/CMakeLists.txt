# The libFuzzer targets (docs/testing.md "Fuzzing"): one per decoder that a
# client's bytes or a stored byte reaches. Built alone (-DENGRAM_FUZZ=ON,
# clang only, scripts/fuzz.sh): the tree then holds these targets and the
# part of each layer they reach, so that a cold build takes minutes.
#
# Every file of ours is compiled with coverage for libFuzzer, ASan and UBSan
# (-fsanitize=fuzzer-no-link,address,undefined); the targets link
# libFuzzer's main. Debian's PCL, SQLite, zlib and Nettle are not
# instrumented: a bug inside them shows only when it corrupts memory of
# ours or crashes.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ENGRAM_FUZZ needs clang (libFuzzer): CXX=clang++")
endif()
if(ENGRAM_SANITIZE)
  message(FATAL_ERROR "ENGRAM_FUZZ sets its own sanitizers: drop ENGRAM_SANITIZE")
endif()
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined
                    -fno-omit-frame-pointer -fno-sanitize-recover=all)
# As in the sanitizer build (CMakeLists.txt): Eigen allocates as PCL does.
add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
add_link_options(-fsanitize=address,undefined)

# Whole layers where the fuzz targets use most of them: they are small.
foreach(layer common api models migrations storage)
  add_subdirectory(${PROJECT_SOURCE_DIR}/${layer}
                   ${CMAKE_BINARY_DIR}/${layer})
endforeach()

# perception/: the cloud readers, and what the knowledge service computes
# from an imported bundle's clouds (GOOD, normals and spin images for grasp
# templates, poses). No scene pipeline, no baselines.
set(P ${PROJECT_SOURCE_DIR}/perception)
add_library(engram_perception ${P}/point_cloud.cc ${P}/cloud_io.cc
            ${P}/ply_header.cc
            ${P}/good.cc ${P}/pose.cc ${P}/normals.cc ${P}/spin_image.cc)
engram_target_options(engram_perception PCH std eigen)
target_link_libraries(engram_perception PUBLIC engram_common Eigen3::Eigen
                      PRIVATE engram_pcl)

# server/: the wire layer, the bundle codec, the knowledge service an import
# is prepared by, and the tokens file parser. No HTTP server, no scene
# service.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ENGRAM_NETTLE REQUIRED IMPORTED_TARGET nettle)
set(S ${PROJECT_SOURCE_DIR}/server)
add_library(engram_server ${S}/auth.cc ${S}/cloud_decode.cc
            ${S}/http_request.cc ${S}/wire.cc ${S}/wire_knowledge.cc
            ${S}/wire_scene.cc ${S}/knowledge_bundle.cc
            ${S}/knowledge_service.cc ${S}/knowledge_settings.cc)
engram_target_options(engram_server)
target_link_libraries(engram_server
  PUBLIC engram_api engram_storage engram_migrations engram_models
         engram_perception engram_common nlohmann_json::nlohmann_json
         Threads::Threads
  PRIVATE PkgConfig::ENGRAM_NETTLE)

# One executable per decoder; the name is the corpus folder's
# (fuzz/corpus/<name>).
set(ENGRAM_FUZZ_TARGETS pcd_fuzz ply_fuzz washington_fuzz base64_fuzz
    cloud_body_fuzz scene_body_fuzz bundle_fuzz tokens_fuzz stored_blob_fuzz)
foreach(target ${ENGRAM_FUZZ_TARGETS})
  add_executable(${target} ${target}.cc)
  engram_target_options(${target} PCH none)
  target_link_libraries(${target} PRIVATE engram_server)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()

# The seed corpus writer (fuzz/make_corpus.sh builds it): engram's own
# encoders on `engram datagen` output. Not part of a fuzz run, so not of
# the default build.
add_executable(fuzz_make_corpus EXCLUDE_FROM_ALL make_corpus.cc)
engram_target_options(fuzz_make_corpus PCH none)
target_link_libraries(fuzz_make_corpus PRIVATE engram_server)
