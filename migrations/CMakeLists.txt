# The numbered migrations, embedded at build time into engram_migrations so
# that the binary carries its own schema.
file(GLOB ENGRAM_MIGRATION_FILES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*.sql)
list(SORT ENGRAM_MIGRATION_FILES)
string(REPLACE ";" "|" ENGRAM_MIGRATION_LIST "${ENGRAM_MIGRATION_FILES}")
set(ENGRAM_MIGRATIONS_CC ${CMAKE_CURRENT_BINARY_DIR}/embedded_migrations.cc)
add_custom_command(
  OUTPUT ${ENGRAM_MIGRATIONS_CC}
  COMMAND ${CMAKE_COMMAND} "-DINPUTS=${ENGRAM_MIGRATION_LIST}"
          -DOUTPUT=${ENGRAM_MIGRATIONS_CC}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  DEPENDS ${ENGRAM_MIGRATION_FILES}
          ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  COMMENT "Embedding migrations/*.sql"
  VERBATIM)
add_library(engram_migrations ${ENGRAM_MIGRATIONS_CC})
engram_target_options(engram_migrations PCH none)
