# The Python client's tests (unittest, standard library only), each module
# one ctest entry. They start the real engramd (and, for the examples, run
# `engram datagen`), so both must be built: scripts/test.sh builds all.
# The C++ client examples are built here too, beside the test that runs
# them (clients/CMakeLists.txt adds only clients/cpp).
if(TARGET engram_client AND NOT TARGET engram_example_teach_from_folder)
  add_subdirectory(${PROJECT_SOURCE_DIR}/clients/cpp/examples
                   ${PROJECT_BINARY_DIR}/clients/cpp/examples)
endif()

# The system interpreter comes first: it is the one whose packages
# scripts/install_deps.sh installs (python3, python3-numpy, python3-venv).
find_program(ENGRAM_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT ENGRAM_PYTHON3)
  find_program(ENGRAM_PYTHON3 NAMES python3)
endif()
if(NOT ENGRAM_PYTHON3)
  message(STATUS "python3 not found: the Python client tests are left out")
  return()
endif()

set(ENGRAM_PYTHON_TEST_ENV
    "ENGRAMD=${PROJECT_BINARY_DIR}/server/engramd"
    "ENGRAM=${PROJECT_BINARY_DIR}/tools/engram"
    "ENGRAM_CPP_EXAMPLES=${PROJECT_BINARY_DIR}/clients/cpp/examples"
    "PYTHONPATH=${PROJECT_SOURCE_DIR}/clients/python"
    "PYTHONDONTWRITEBYTECODE=1"
    "ENGRAM_TEST=1")
file(GLOB ENGRAM_PYTHON_TESTS CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(test_file ${ENGRAM_PYTHON_TESTS})
  get_filename_component(module ${test_file} NAME_WE)
  add_test(NAME python_${module}
           COMMAND ${ENGRAM_PYTHON3} -m unittest -v ${module}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python_${module} PROPERTIES
                       ENVIRONMENT "${ENGRAM_PYTHON_TEST_ENV}"
                       TIMEOUT 600)
endforeach()
