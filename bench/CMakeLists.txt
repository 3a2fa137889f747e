# Every bench/*.cc joins engram_bench; each file registers its benchmarks.
file(GLOB ENGRAM_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(engram_bench ${ENGRAM_BENCH_SOURCES})
engram_target_options(engram_bench)
target_compile_definitions(engram_bench PRIVATE
    ENGRAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(engram_bench PRIVATE engram_perception engram_synthetic
                      benchmark::benchmark)
foreach(lib engram_models engram_storage engram_server)
  if(TARGET ${lib})
    target_link_libraries(engram_bench PRIVATE ${lib})
  endif()
endforeach()
# Scene benchmarks render their scenes with the datagen camera.
if(TARGET engram_datagen)
  target_sources(engram_bench PRIVATE
                 ${PROJECT_SOURCE_DIR}/tests/testing/scene_sequences.cc)
  target_link_libraries(engram_bench PRIVATE engram_datagen)
endif()
