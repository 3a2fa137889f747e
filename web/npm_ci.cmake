# Runs `npm ci` in web/ unless node_modules already holds exactly this
# package-lock.json (copied there after each successful install). The tree's
# node_modules is shared by every build directory: a second build directory
# must not wipe it while another one (or its browser test) is using it.
# Usage: cmake -DNPM=... -DWEB=... -P npm_ci.cmake (run under flock).
set(installed ${WEB}/node_modules/.engram-package-lock.json)
if(EXISTS ${installed})
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files
                          ${WEB}/package-lock.json ${installed}
                  RESULT_VARIABLE differs)
  if(differs EQUAL 0)
    return()
  endif()
endif()
execute_process(COMMAND ${NPM} ci --no-audit --no-fund --loglevel=error
                WORKING_DIRECTORY ${WEB} RESULT_VARIABLE failed)
if(failed)
  message(FATAL_ERROR "npm ci failed in ${WEB} (the npm registry must be "
                      "reachable once; docs/web.md)")
endif()
file(COPY_FILE ${WEB}/package-lock.json ${installed})
