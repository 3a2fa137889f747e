add_executable(engram_bench bench_main.cc perception_bench.cc)
engram_target_options(engram_bench)
target_compile_definitions(engram_bench PRIVATE
    ENGRAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(engram_bench PRIVATE engram_perception engram_synthetic
                      benchmark::benchmark)
