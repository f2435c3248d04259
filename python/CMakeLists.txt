# python: the module `ratsim` (pybind11). The extension ratsim._ratsim and the package's .py files
# go to ${CMAKE_BINARY_DIR}/python/ratsim, so `PYTHONPATH=build/python python3 -c "import ratsim"`
# works from the build tree without installing anything. docs/python.md has the API.

# Debian's interpreter first: its packages (python3-numpy, python3-pytest) are the ones setup.sh
# installs, while a pyenv or venv python earlier on PATH usually lacks numpy.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the ratsim module is built for")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(NOT Python3_FOUND)
  message(STATUS "ratsim Python module: no Python 3 with headers (apt install python3-dev): skipped")
  return()
endif()
# pybind11 uses the Python3 found above (pybind11 >= 2.6 honours Python3_FOUND).
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "ratsim Python module: pybind11 not found (apt install pybind11-dev): skipped")
  return()
endif()
message(STATUS "ratsim Python module: for ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 ${pybind11_VERSION}")

set(RATSIM_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)

# NO_EXTRAS: no LTO (the module links big static libraries; LTO would only slow the link).
pybind11_add_module(ratsim_python NO_EXTRAS
  src/module.cpp
  src/common.cpp
  src/frames.cpp
  src/scenario.cpp
  src/run.cpp
  src/score.cpp
  src/slam.cpp
)
set_target_properties(ratsim_python PROPERTIES OUTPUT_NAME _ratsim
                                               LIBRARY_OUTPUT_DIRECTORY ${RATSIM_PYTHON_DIR}/ratsim)
target_link_libraries(ratsim_python PRIVATE ratsim_cli ratsim::scenarios ratsim::sim ratsim::ratslam ratslam_io
                                            nlohmann_json::nlohmann_json fmt::fmt)
ratsim_target_options(ratsim_python)

# The pure-Python part, copied next to the extension (configure_file re-runs when a file changes).
file(GLOB RATSIM_PY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ratsim/*.py)
foreach(f ${RATSIM_PY_FILES})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${RATSIM_PYTHON_DIR}/ratsim/${name} COPYONLY)
endforeach()

# Tests: one ctest test per tests/python/test_*.py, run by pytest, label `python`.
if(RATSIM_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy, pytest"
                  RESULT_VARIABLE ratsim_pytest_missing OUTPUT_QUIET ERROR_QUIET)
  if(ratsim_pytest_missing)
    message(STATUS "ratsim Python tests: ${Python3_EXECUTABLE} lacks numpy or pytest "
                   "(apt install python3-numpy python3-pytest): not added")
  else()
    file(GLOB RATSIM_PY_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/python/test_*.py)
    foreach(t ${RATSIM_PY_TESTS})
      get_filename_component(stem ${t} NAME_WE)
      # -p no:cacheprovider: no .pytest_cache in the source tree.
      add_test(NAME python.${stem}
               COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t}
               WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
      set_tests_properties(python.${stem} PROPERTIES LABELS python TIMEOUT 300 ENVIRONMENT
                           "PYTHONPATH=${RATSIM_PYTHON_DIR};RATSIM_EXE=$<TARGET_FILE:ratsim>;RATSIM_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
    endforeach()
  endif()
endif()
