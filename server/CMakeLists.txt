# The knowledge server: use cases, auth, metrics, HTTP (cpp-httplib, only in
# .cc files), and the engramd program.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ENGRAM_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(ENGRAM_NETTLE REQUIRED IMPORTED_TARGET nettle)

add_library(engram_server knowledge_service.cc cloud_decode.cc auth.cc
            metrics.cc log.cc config.cc http_server.cc connection_pool.cc
            guarded_http.cc working_memory.cc
            scene_service.cc http_request.cc wire.cc wire_knowledge.cc
            wire_scene.cc wire_admin.cc knowledge_bundle.cc
            admin_routes.cc knowledge_routes.cc scene_routes.cc
            console_routes.cc replication.cc knowledge_settings.cc)
engram_target_options(engram_server)
target_compile_definitions(engram_server PRIVATE
    ENGRAM_VERSION="${PROJECT_VERSION}"
    ENGRAM_WEB_ROOT="${CMAKE_BINARY_DIR}/web/dist")
target_link_libraries(engram_server
  PUBLIC engram_api engram_storage engram_migrations engram_models
         engram_perception
         engram_common nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE PkgConfig::ENGRAM_HTTPLIB PkgConfig::ENGRAM_NETTLE)

add_executable(engramd engramd_main.cc)
engram_target_options(engramd PCH none)
target_link_libraries(engramd PRIVATE engram_server)
