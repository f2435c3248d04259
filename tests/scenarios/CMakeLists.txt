add_executable(scenarios_test evaluation_test.cpp)
target_link_libraries(scenarios_test PRIVATE ratsim::scenarios GTest::gtest_main)
ratsim_target_options(scenarios_test)
gtest_discover_tests(scenarios_test PROPERTIES LABELS unit)
