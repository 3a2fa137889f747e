# engram_datagen: triangle meshes of household objects, OBJ loading, an
# Embree ray-casting depth camera, and the dataset writer of `engram datagen`.
# Embree, tinyobjloader and nlohmann-json stay inside the .cc files.
find_package(embree 3.13 REQUIRED)
find_package(tinyobjloader REQUIRED)
file(GLOB ENGRAM_DATAGEN_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(engram_datagen ${ENGRAM_DATAGEN_SOURCES})
engram_target_options(engram_datagen)
target_link_libraries(engram_datagen
  PUBLIC engram_perception engram_synthetic
  PRIVATE embree tinyobjloader::tinyobjloader nlohmann_json::nlohmann_json)
