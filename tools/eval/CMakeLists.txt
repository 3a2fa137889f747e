# engram_eval: the simulated teacher (docs/design.md section 9), the
# learners it can drive, descriptor caching, and the reports of `engram eval`.
file(GLOB ENGRAM_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(engram_eval ${ENGRAM_EVAL_SOURCES})
engram_target_options(engram_eval)
target_link_libraries(engram_eval
  PUBLIC engram_perception engram_models
  PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
# The HTTP learner (engram eval --server) talks to engramd through the C++ client.
target_link_libraries(engram_eval PUBLIC engram_client)
