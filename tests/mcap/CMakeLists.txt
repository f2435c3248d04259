# MCAP interop test (label `interop`, run_mcap_test.cmake): ratsim's MCAP files read by the
# reference TypeScript reader, @mcap/core, with fzstd for the chunks (both from package-lock.json,
# installed into the build folder). It needs Node.js 18 or newer with npm. Without them the test
# is still registered and fails saying what is missing, so a machine without node cannot pass by
# skipping; -DRATSIM_MCAP_TESTS=OFF leaves it out.
option(RATSIM_MCAP_TESTS "Register the MCAP interop test (needs node >= 18 and npm)" ON)
if(NOT RATSIM_MCAP_TESTS)
  return()
endif()
find_program(NODE node)
find_program(NPM npm)
set(missing "")
foreach(tool NODE NPM)
  if(NOT ${tool})
    string(TOLOWER ${tool} name)
    list(APPEND missing ${name})
  endif()
endforeach()
if(NODE)
  execute_process(COMMAND ${NODE} --version OUTPUT_VARIABLE node_version OUTPUT_STRIP_TRAILING_WHITESPACE)
  string(REGEX REPLACE "^v" "" node_version "${node_version}")
  if(node_version VERSION_LESS 18)
    list(APPEND missing "node >= 18 (${NODE} is ${node_version})")
  endif()
endif()
if(missing)
  string(REPLACE ";" ", " missing "${missing}")
  set(why "interop.mcap needs ${missing}: install it or configure with -DRATSIM_MCAP_TESTS=OFF")
  message(WARNING "${why}")
  add_test(NAME interop.mcap COMMAND ${CMAKE_COMMAND} "-DMISSING=${why}" -P ${CMAKE_CURRENT_SOURCE_DIR}/run_mcap_test.cmake)
else()
  add_test(NAME interop.mcap
           COMMAND ${CMAKE_COMMAND} -DRATSIM=$<TARGET_FILE:ratsim> -DSRC=${CMAKE_CURRENT_SOURCE_DIR}
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/runs -DNODE=${NODE} -DNPM=${NPM}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_mcap_test.cmake)
endif()
set_tests_properties(interop.mcap PROPERTIES LABELS interop TIMEOUT 900)
