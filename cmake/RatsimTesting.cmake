# ratsim_unit_test(NAME SOURCES a.cpp ... LIBS lib ...): a Google Test executable whose tests
# carry the ctest label `unit`.
function(ratsim_unit_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  ratsim_target_options(${name})
  set(env "")
  if(RATSIM_SANITIZE)
    # Mesa's driver keeps allocations for the process lifetime; see tests/lsan.supp.
    set(env ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp")
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS unit ${env} DISCOVERY_TIMEOUT 60)
endfunction()
