# ratsim_unit_test(NAME SOURCES a.cpp ... LIBS lib ... [OWN_MAIN]): a Google Test executable whose
# tests carry the ctest label `unit`. OWN_MAIN: the sources define main() (e.g. to re-run the
# binary as a helper child process) instead of linking gtest_main. The target `unit_tests` builds
# every such executable and what they run (the sanitiser build needs nothing else).
add_custom_target(unit_tests)

# One precompiled header shared by every unit test: Google Test and nlohmann/json are a large part
# of a test file's compile time (fusion_test.cpp under ASan+UBSan: 103 CPU-s, 64 with it). Only
# headers on the compiler's default path, so a test that could not use the PCH still compiles. An
# executable like the tests, so that it is compiled with their flags (-fPIE where PIC is on for
# the Python module; GCC ignores a PCH built with other code-model flags).
add_executable(ratsim_test_pch ${PROJECT_SOURCE_DIR}/tests/test_pch.cpp)
target_link_libraries(ratsim_test_pch PRIVATE GTest::gtest)
target_precompile_headers(ratsim_test_pch PRIVATE <gtest/gtest.h> <nlohmann/json.hpp> <algorithm>
                          <cmath> <cstdint> <filesystem> <fstream> <map> <memory> <random> <sstream>
                          <string> <vector>)
ratsim_target_options(ratsim_test_pch)

function(ratsim_unit_test name)
  cmake_parse_arguments(ARG "OWN_MAIN" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  if(ARG_OWN_MAIN)
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest)
  else()
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  endif()
  ratsim_target_options(${name})
  target_precompile_headers(${name} REUSE_FROM ratsim_test_pch)
  set(env "")
  if(RATSIM_SANITIZE)
    # Mesa's driver keeps allocations for the process lifetime; see tests/lsan.supp.
    set(env ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp")
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS unit ${env} DISCOVERY_TIMEOUT 60)
  add_dependencies(unit_tests ${name})
endfunction()

# ratsim_tsan_test(NAME TARGET FILTER): the Google Tests of TARGET matching FILTER as one ctest test
# `tsan.NAME` with the label `tsan`, in the ThreadSanitizer build only. The target `tsan_tests`
# builds just what these tests run (a whole-project TSan build is slow).
if(RATSIM_TSAN)
  add_custom_target(tsan_tests)
endif()
function(ratsim_tsan_test name target filter)
  if(NOT RATSIM_TSAN)
    return()
  endif()
  add_test(NAME tsan.${name} COMMAND ${target} --gtest_filter=${filter})
  # Mesa's llvmpipe synchronises its own threads in code TSan does not see; see tests/tsan.supp.
  set_tests_properties(tsan.${name} PROPERTIES LABELS tsan TIMEOUT 1200 ENVIRONMENT
                       "TSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/tsan.supp")
  add_dependencies(tsan_tests ${target})
endfunction()
