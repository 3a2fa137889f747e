# engram_grasp_bench: the MuJoCo grasp benchmark of issue 8 (objects, the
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
