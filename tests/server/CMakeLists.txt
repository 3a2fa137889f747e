# Every *_test.cc here joins server_tests: service tests in process, and
# end-to-end tests that run the real engramd (and engram; built first), on
# SQLite files or on a private PostgreSQL server
# (tests/testing/postgres_cluster.h).
find_package(SQLite3 REQUIRED)
file(GLOB ENGRAM_SERVER_TESTS CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
engram_test(server_tests
  SOURCES ${ENGRAM_SERVER_TESTS} ../testing/scene_sequences.cc
  LIBS engram_server engram_client engram_synthetic engram_datagen
       engram_test_postgres SQLite::SQLite3)
add_dependencies(server_tests engramd engram)
