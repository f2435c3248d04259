# Shared by the -P scripts of the npm-based tests (tests/browser, tests/mcap), registered with
# cmake/RatsimNodeTest.cmake. Include it first: include(${CMAKE_CURRENT_LIST_DIR}/../node_test.cmake)

# Fails with -DMISSING (a tool CMake did not find: never a silent skip), checks that every
# variable named is given, and sets ROOT, the source tree.
macro(ratsim_node_script_start script)
  if(MISSING)
    message(FATAL_ERROR "${MISSING}")
  endif()
  cmake_policy(VERSION 3.22)
  foreach(var ${ARGN})
    if(NOT ${var})
      message(FATAL_ERROR "${script} needs -D${var}=...")
    endif()
  endforeach()
  get_filename_component(ROOT "${SRC}/../.." ABSOLUTE)
endmacro()

# ratsim_step(what ARGS...): runs ${RATSIM} ARGS, failing with its output when it exits non-zero.
function(ratsim_step what)
  execute_process(COMMAND ${RATSIM} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "ratsim ${what} exited with ${rc}:\n${out}${err}")
  endif()
endfunction()

# ratsim_npm_ci(SRC NPM_DIR NPM [FILE...]): the npm packages of SRC/package-lock.json installed into
# NPM_DIR (a build folder) once per lock: a stamp holds the hash of the lock installed. SRC's
# package.json, the lock and FILEs (the checker scripts) are copied beside node_modules, since an
# ES module resolves its imports from its own folder, not from NODE_PATH. No npm package may
# download a browser of its own (PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD): Chromium is Debian's.
function(ratsim_npm_ci src npm_dir npm)
  file(MAKE_DIRECTORY ${npm_dir})
  foreach(f package.json package-lock.json ${ARGN})
    file(COPY_FILE ${src}/${f} ${npm_dir}/${f} ONLY_IF_DIFFERENT)
  endforeach()
  file(SHA256 ${src}/package-lock.json lock_sha)
  set(stamp ${npm_dir}/node_modules/.ratsim-lock.sha256)
  set(installed "")
  if(EXISTS ${stamp})
    file(READ ${stamp} installed)
  endif()
  if(installed STREQUAL lock_sha)
    message("npm packages already installed in ${npm_dir}/node_modules (same lock)")
    return()
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -E env PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm_config_update_notifier=false
                          ${npm} ci --no-audit --no-fund
                  WORKING_DIRECTORY ${npm_dir} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "npm ci in ${npm_dir} exited with ${rc}:\n${out}${err}")
  endif()
  file(WRITE ${stamp} "${lock_sha}")
  message("installed the npm packages of ${src}/package-lock.json into ${npm_dir}/node_modules")
endfunction()
