add_library(engram_synthetic synthetic_shapes.cc)
engram_target_options(engram_synthetic PCH none)
target_link_libraries(engram_synthetic PUBLIC engram_perception)

# Tool libraries, each in its own folder when present.
foreach(sub datagen eval grasp_bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()

# The `engram` program: main plus every *_command.cc (one file per
# subcommand), linked with whatever layers exist.
file(GLOB ENGRAM_COMMAND_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*_command.cc)
# The commands of remote mode (remote_command.cc), by family.
file(GLOB ENGRAM_REMOTE_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/remote/*.cc)
add_executable(engram engram_main.cc local_knowledge.cc ${ENGRAM_COMMAND_SOURCES}
               ${ENGRAM_REMOTE_SOURCES})
engram_target_options(engram)
target_link_libraries(engram PRIVATE engram_perception engram_synthetic
                      nlohmann_json::nlohmann_json Threads::Threads)
foreach(lib engram_models engram_storage engram_api engram_client
        engram_server engram_datagen engram_eval engram_grasp_bench)
  if(TARGET ${lib})
    target_link_libraries(engram PRIVATE ${lib})
  endif()
endforeach()
