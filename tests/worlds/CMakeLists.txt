add_executable(indoor_worlds_test indoor_worlds_test.cpp)
target_link_libraries(indoor_worlds_test PRIVATE ratsim_worlds GTest::gtest_main)
ratsim_target_options(indoor_worlds_test)
gtest_discover_tests(indoor_worlds_test PROPERTIES LABELS unit)

# Outdoor worlds (park, suburb).
add_executable(outdoor_worlds_test outdoor_worlds_test.cpp)
target_link_libraries(outdoor_worlds_test PRIVATE ratsim_worlds GTest::gtest_main)
ratsim_target_options(outdoor_worlds_test)
gtest_discover_tests(outdoor_worlds_test PROPERTIES LABELS unit)
