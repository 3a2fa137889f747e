add_library(engram_synthetic synthetic_shapes.cc)
engram_target_options(engram_synthetic)
target_link_libraries(engram_synthetic PUBLIC engram_perception)

add_executable(engram engram_main.cc describe_command.cc synth_command.cc)
engram_target_options(engram)
target_link_libraries(engram PRIVATE engram_perception engram_synthetic
                      nlohmann_json::nlohmann_json)
