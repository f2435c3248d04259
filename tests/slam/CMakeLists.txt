# Unit tests of the ratslam library, one executable per module, mirroring slam/src.

function(ratslam_unit_test name source)
  add_executable(${name} ${source} ${ARGN})
  target_link_libraries(${name} PRIVATE ratsim::ratslam GTest::gtest_main)
  ratsim_target_options(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES LABELS unit)
endfunction()

ratslam_unit_test(pose_cells_test pose_cells_test.cpp)
ratslam_unit_test(view_templates_test view_templates_test.cpp)
ratslam_unit_test(visual_odometry_test visual_odometry_test.cpp)
ratslam_unit_test(experience_map_test experience_map_test.cpp)
ratslam_unit_test(pipeline_test pipeline_test.cpp)
ratslam_unit_test(sad_test sad_test.cpp)
ratslam_unit_test(params_test params_test.cpp)

ratslam_unit_test(params_json_test io/params_json_test.cpp)
target_link_libraries(params_json_test PRIVATE ratsim::ratslam_io)

# The SAD kernel is chosen once per process; run the SAD tests again with each slower kernel
# forced, so every code path is compared with the scalar reference on this CPU.
foreach(kernel sse2 scalar)
  gtest_discover_tests(sad_test TEST_PREFIX "${kernel}." DISCOVERY_TIMEOUT 30
                       PROPERTIES LABELS unit ENVIRONMENT "RATSLAM_SAD_KERNEL=${kernel}")
endforeach()
