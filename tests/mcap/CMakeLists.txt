# MCAP interop test (label `interop`, run_mcap_test.cmake): ratsim's MCAP files read by the
# reference TypeScript reader, @mcap/core, with fzstd for the chunks (both from package-lock.json,
# installed into the build folder). It needs Node.js 18 or newer with npm. Without them the test
# is still registered and fails saying what is missing, so a machine without node cannot pass by
# skipping; -DRATSIM_MCAP_TESTS=OFF leaves it out.
option(RATSIM_MCAP_TESTS "Register the MCAP interop test (needs node >= 18 and npm)" ON)
if(NOT RATSIM_MCAP_TESTS)
  return()
endif()
include(${PROJECT_SOURCE_DIR}/cmake/RatsimNodeTest.cmake)
ratsim_node_test(interop.mcap SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/run_mcap_test.cmake NODE_MIN 18
                 LABELS interop TIMEOUT 900 HINT "install it or configure with -DRATSIM_MCAP_TESTS=OFF")
