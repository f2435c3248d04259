# ratsim_unit_test(NAME SOURCES a.cpp ... LIBS lib ...): a Google Test executable whose tests
# carry the ctest label `unit`.
function(ratsim_unit_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  ratsim_target_options(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
endfunction()
