# Turns the numbered migrations into a .cc file (run by CMake at build time).
# Inputs: INPUTS (the .sql files, "|"-separated), OUTPUT (the .cc to write),
# and optionally FUNCTION (the function that returns the list, default All)
# and SOURCE (the files as the generated comment names them, default
# migrations/*.sql).
if(NOT FUNCTION)
  set(FUNCTION All)
endif()
if(NOT SOURCE)
  set(SOURCE "migrations/*.sql")
endif()
string(REPLACE "|" ";" files "${INPUTS}")
list(SORT files)
set(body "")
set(expected 1)
foreach(file ${files})
  get_filename_component(name ${file} NAME)
  if(NOT name MATCHES "^([0-9][0-9][0-9][0-9])_[a-z0-9_]+\\.sql$")
    message(FATAL_ERROR "migration ${name}: the name must be NNNN_lower_snake.sql")
  endif()
  math(EXPR version "${CMAKE_MATCH_1}")
  if(NOT version EQUAL expected)
    message(FATAL_ERROR "migration ${name}: expected number ${expected}; numbers start at 1 with no gaps")
  endif()
  math(EXPR expected "${expected} + 1")
  file(READ ${file} sql)
  string(FIND "${sql}" ")engram_sql\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "migration ${name} contains the raw-string delimiter")
  endif()
  string(APPEND body "      {${version}, \"${name}\", R\"engram_sql(${sql})engram_sql\"},\n")
endforeach()
set(content "// Generated from ${SOURCE} by embed_migrations.cmake. Do not edit.
#include \"migrations/migrations.h\"

namespace engram::migrations {

const std::vector<Migration>& ${FUNCTION}() {
  static const std::vector<Migration> all = {
${body}  };
  return all;
}

}  // namespace engram::migrations
")
# Only rewrite when the content changes, so that nothing rebuilds needlessly.
if(EXISTS ${OUTPUT})
  file(READ ${OUTPUT} old)
  if(old STREQUAL content)
    return()
  endif()
endif()
file(WRITE ${OUTPUT} "${content}")
