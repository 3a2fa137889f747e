# The numbered migrations, embedded at build time into engram_migrations so
# that the binary carries its own schema: migrations/*.sql for the SQLite
# store (migrations::All) and migrations/postgresql/*.sql for the PostgreSQL
# store (migrations::PostgresAll), one PostgreSQL file for each SQLite file,
# with the same number and name.
file(GLOB ENGRAM_MIGRATION_FILES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*.sql)
list(SORT ENGRAM_MIGRATION_FILES)
file(GLOB ENGRAM_POSTGRES_MIGRATION_FILES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/postgresql/*.sql)
list(SORT ENGRAM_POSTGRES_MIGRATION_FILES)

# The two lists name the same files: a schema change is made for both stores.
set(sqlite_names)
foreach(file ${ENGRAM_MIGRATION_FILES})
  get_filename_component(name ${file} NAME)
  list(APPEND sqlite_names ${name})
endforeach()
set(postgres_names)
foreach(file ${ENGRAM_POSTGRES_MIGRATION_FILES})
  get_filename_component(name ${file} NAME)
  list(APPEND postgres_names ${name})
endforeach()
if(NOT sqlite_names STREQUAL postgres_names)
  message(FATAL_ERROR "migrations/postgresql/ must have one file of the same "
          "name for each migrations/*.sql: ${sqlite_names} against "
          "${postgres_names}")
endif()

# embedded_migrations.cc (SQLite) and embedded_postgres_migrations.cc.
function(engram_embed_migrations output function source)
  set(files ${ARGN})
  string(REPLACE ";" "|" list "${files}")
  add_custom_command(
    OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} "-DINPUTS=${list}" -DOUTPUT=${output}
            -DFUNCTION=${function} "-DSOURCE=${source}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
    DEPENDS ${files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
    COMMENT "Embedding ${source}"
    VERBATIM)
endfunction()
set(ENGRAM_MIGRATIONS_CC ${CMAKE_CURRENT_BINARY_DIR}/embedded_migrations.cc)
set(ENGRAM_POSTGRES_MIGRATIONS_CC
    ${CMAKE_CURRENT_BINARY_DIR}/embedded_postgres_migrations.cc)
engram_embed_migrations(${ENGRAM_MIGRATIONS_CC} All "migrations/*.sql"
                        ${ENGRAM_MIGRATION_FILES})
engram_embed_migrations(${ENGRAM_POSTGRES_MIGRATIONS_CC} PostgresAll
                        "migrations/postgresql/*.sql"
                        ${ENGRAM_POSTGRES_MIGRATION_FILES})
add_library(engram_migrations ${ENGRAM_MIGRATIONS_CC}
            ${ENGRAM_POSTGRES_MIGRATIONS_CC})
engram_target_options(engram_migrations PCH none)
