# The clients of engramd; each subfolder with a CMakeLists.txt joins.
foreach(sub cpp)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
