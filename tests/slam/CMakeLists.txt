# Unit tests of the ratslam library, one executable per module, mirroring slam/src.
foreach(module image template_search pose_cells view_templates visual_odometry experience_map pipeline sad params seqslam)
  ratsim_unit_test(${module}_test SOURCES ${module}_test.cpp LIBS ratsim::ratslam)
endforeach()
ratsim_unit_test(params_json_test SOURCES io/params_json_test.cpp LIBS ratsim::ratslam_io)
# Fusion also checks its fields' JSON overrides, hence ratslam_io.
ratsim_unit_test(fusion_test SOURCES fusion_test.cpp LIBS ratsim::ratslam_io)

# The SAD kernel is chosen once per process; run the SAD tests again with each slower kernel
# forced, so every code path is compared with the scalar reference on this CPU.
foreach(kernel sse2 scalar)
  gtest_discover_tests(sad_test TEST_PREFIX "${kernel}." DISCOVERY_TIMEOUT 30
                       PROPERTIES LABELS unit ENVIRONMENT "RATSLAM_SAD_KERNEL=${kernel}")
endforeach()
