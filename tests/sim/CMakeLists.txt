add_executable(world_test world_test.cpp)
target_link_libraries(world_test PRIVATE ratsim_sim GTest::gtest_main)
ratsim_target_options(world_test)
gtest_discover_tests(world_test PROPERTIES LABELS unit)
