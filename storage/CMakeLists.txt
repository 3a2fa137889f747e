# SQLite, libpq and zlib stay inside the .cc files; the headers use Eigen and
# the perception value types only.
find_package(SQLite3 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ENGRAM_LIBPQ REQUIRED IMPORTED_TARGET libpq)
add_library(engram_storage cloud_blob.cc store_common.cc sqlite_statement.cc
            sqlite_store.cc postgres_connection.cc postgres_store.cc
            open_store.cc lock_file.cc copy_knowledge.cc)
engram_target_options(engram_storage PCH std eigen)
target_link_libraries(engram_storage
  PUBLIC engram_common engram_perception Eigen3::Eigen
  PRIVATE engram_migrations SQLite::SQLite3 PkgConfig::ENGRAM_LIBPQ
          ZLIB::ZLIB nlohmann_json::nlohmann_json)
