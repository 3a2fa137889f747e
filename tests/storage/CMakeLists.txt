# Every *_test.cc here joins storage_tests: SQLite in :memory: and temp
# files, PostgreSQL on a private server the tests start
# (tests/testing/postgres_cluster.h).
find_package(SQLite3 REQUIRED)
file(GLOB ENGRAM_STORAGE_TESTS CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
engram_test(storage_tests
  SOURCES ${ENGRAM_STORAGE_TESTS}
  LIBS engram_storage engram_migrations engram_synthetic engram_test_postgres
       SQLite::SQLite3)
