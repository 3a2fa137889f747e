# engram_grasp_bench: the MuJoCo grasp benchmark (objects, the
# simulator with its ray-cast camera, demonstrations, the protocol). MuJoCo
# and tinyobjloader stay inside the .cc files.
find_package(mujoco 2.2 REQUIRED)
find_package(tinyobjloader REQUIRED)
file(GLOB ENGRAM_GRASP_BENCH_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(engram_grasp_bench ${ENGRAM_GRASP_BENCH_SOURCES})
engram_target_options(engram_grasp_bench)
target_link_libraries(engram_grasp_bench
  PUBLIC engram_common engram_perception engram_models engram_datagen
         engram_client
  PRIVATE mujoco::mujoco tinyobjloader::tinyobjloader
          nlohmann_json::nlohmann_json)

# engram_bench (bench/, added after the layers) globs bench/grasp_sim_bench.cc
# and links only the lower layers by itself: link this library into it once
# the top directory is done.
function(engram_grasp_bench_link_bench)
  if(TARGET engram_bench)
    target_link_libraries(engram_bench PRIVATE engram_grasp_bench)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR}
               CALL engram_grasp_bench_link_bench)
